// The C++ side of mechsearch.SearchEnv: an object set and a configuration, one heap at a
// time, and the search trial on it driven one action at a time from Python.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "mechsearch/models/object_set.h"
#include "mechsearch/perception/recognition.h"
#include "mechsearch/policies/config.h"
#include "mechsearch/policies/search_policy.h"
#include "mechsearch/policies/search_trial.h"
#include "mechsearch/sim/heap.h"
#include "mechsearch/sim/heap_sim.h"
#include "mechsearch/sim/renderer.h"

namespace mechsearch::python {

// Owns its renderer (an EGL context made on the constructing thread: use it on that thread),
// generator, planners and the current heap. Neither copyable nor movable.
class Episode {
 public:
  // throws std::invalid_argument for a size outside 1..kMaxHeapObjects
  Episode(ObjectSet objects, SimulationConfig config, int num_objects);
  Episode(const Episode&) = delete;
  Episode& operator=(const Episode&) = delete;

  // generates the heap of `heap_seed` (as the study does for that seed) and starts a trial
  // on it whose random streams come from trial_seed. Throws std::runtime_error when the heap
  // could not be generated (the previous trial is gone either way).
  void Reset(uint64_t heap_seed, uint64_t trial_seed);
  bool started() const { return trial_ != nullptr; }
  // the current trial and heap; throw std::logic_error before the first Reset
  SearchTrial& trial();
  HeapSim& sim();

  // the planner's best action of a primitive on a label of the current observation, drawn
  // from the seed SelectAction would give it at this action
  Action Plan(Primitive primitive, int label);
  // the seed's rule over a priority list (SelectAction), as a policy that pushes or not
  Decision Select(const std::vector<int>& priority, bool pushes);
  // a registered policy's priority list for the current observation (draws from the
  // trial's policy stream, as RunTrial does once per action)
  std::vector<int> Prioritize(const std::string& policy);
  // the current state in colour, from the heap's camera
  cv::Mat RenderRgb();

  const ObjectSet& objects() const { return objects_; }
  const SimulationConfig& config() const { return config_; }
  int num_objects() const { return num_objects_; }
  uint64_t heap_seed() const { return heap_seed_; }
  double heap_seconds() const { return heap_s_; }
  Renderer& renderer() { return renderer_; }

 private:
  ObjectSet objects_;
  SimulationConfig config_;
  int num_objects_;
  Renderer renderer_;
  HeapGenerator generator_;
  std::unique_ptr<GraspTableStore> tables_;
  OwnedPlanners planners_;
  PolicyRegistry registry_ = PolicyRegistry::Builtin();
  std::map<std::string, std::unique_ptr<SearchPolicy>> policies_;
  std::optional<HeapSim> sim_;
  std::optional<TargetRecognizer> recognizer_;
  std::unique_ptr<SearchTrial> trial_;
  uint64_t heap_seed_ = 0;
  double heap_s_ = 0;
};

}  // namespace mechsearch::python
