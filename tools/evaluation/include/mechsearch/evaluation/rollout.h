// One trial of the study, shown action by action: a picture of each action (the goal's mask,
// the action drawn, the target outlined), the trial's record, and the executed motion on
// video (`mechsearch rollout`). Oracle perception only.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>

#include <opencv2/core.hpp>

#include "mechsearch/models/object_set.h"
#include "mechsearch/policies/config.h"
#include "mechsearch/policies/search_trial.h"

namespace mechsearch {

struct RolloutConfig {
  std::string policy = "largest-first";
  int num_objects = 15;
  int heap = 0;                 // index within the study (a trial's heap_index)
  uint64_t seed = 0;            // the study's base seed
  std::filesystem::path out;    // action_NN.png and trial.json
  std::filesystem::path video;  // the motion seen by the overhead camera (MJPEG AVI); empty: none
  int video_every = 5;          // simulated steps per video frame
};

// the picture of action `step` of `policy`: the observation with the goal's mask and the
// action drawn, the target's visible part outlined in yellow when it is not the goal, and a
// caption and legend
cv::Mat RolloutPicture(const Observation& obs, const Decision& decision, const ActionRecord& record,
                       const std::string& policy, int step);

// runs the study's trial of config.policy on its heap (the same heap, seed and start as
// `study run`) and writes its pictures, trial.json and the video. `on_action` (step, record)
// is called after each action. Throws std::invalid_argument for a configuration with
// perception other than the oracle or an unknown policy, std::runtime_error for a video that
// cannot be opened or a heap that cannot be generated.
TrialRecord RunRollout(const ObjectSet& objects, const SimulationConfig& config,
                       const RolloutConfig& rollout,
                       const std::function<void(int, const ActionRecord&)>& on_action = {});

// the table the command prints: its header, and the line of one action
std::string RolloutHeader();
std::string RolloutActionLine(int step, const ActionRecord& record);

}  // namespace mechsearch
