// What a policy sees: images, the camera, object masks and the known bin. Never the
// MuJoCo state, so the same policy could run on a real camera; only the seed simulator's
// full-state planners read the simulation, through `state`.
#pragma once

#include <vector>

#include <opencv2/core.hpp>

#include "mechsearch/sim/action.h"
#include "mechsearch/sim/camera.h"
#include "mechsearch/sim/scene.h"

namespace mechsearch {

class HeapSim;

// one earlier action of the trial as the robot knows it: what it did where, and whether it
// got what it grasped out (pushes: whether it was executed). Value type.
struct PastAction {
  Primitive primitive = Primitive::kSuction;
  int label = 0;  // the label it acted on, in the observation of its own step
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // world: contact, grasp centre, push start
  bool success = false;
};

// Value type (cv::Mat members share pixels on copy; clone to modify).
struct Observation {
  cv::Mat depth;   // CV_32FC1 metres, planar z; 0 = no return
  cv::Mat rgb;     // CV_8UC3 (optional)
  cv::Mat labels;  // CV_16UC1 instance ids from perception or the oracle; 0 = none
  Camera camera;
  BinSpec bin;           // the bin's known geometry (floor at z = 0, centred at the origin)
  int target_label = 0;  // label recognised as the target; 0 = not visible
  // derived once from depth: world point and normal of every pixel (CV_32FC3, NaN = none)
  cv::Mat points;
  cv::Mat normals;
  // the trial's actions so far, oldest first (what a policy may remember; labels of RGB-D
  // segments change from view to view: LabelAt(position) finds the object now)
  std::vector<PastAction> history;
  // the simulation, for the full-state planners of the seed's simulator (seed_simulator.h);
  // null otherwise. Not owned; policies do not read it
  const HeapSim* state = nullptr;

  // binary mask (CV_8U, 255) of one label
  cv::Mat Mask(int label) const { return labels == label; }
  // the labels present, ascending
  std::vector<int> Labels() const;
  // pixels of each label, indexed by label (size: largest label + 1; index 0 is background)
  std::vector<int> LabelAreas() const;
  // the label at the pixel a world point projects to (0: none, or outside the image)
  int LabelAt(const Eigen::Vector3d& world) const;
};

// fills points and normals from depth and camera
Observation MakeObservation(cv::Mat depth, cv::Mat rgb, cv::Mat labels, const Camera& camera,
                            const BinSpec& bin, int target_label);

}  // namespace mechsearch
