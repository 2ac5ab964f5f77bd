// The target image set: the target object alone in the empty bin, dropped to stable resting
// poses and turned about the vertical, rendered by the overhead camera and cropped.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "mechsearch/models/object_model.h"
#include "mechsearch/perception/recognition.h"
#include "mechsearch/sim/renderer.h"
#include "mechsearch/sim/scene.h"

namespace mechsearch {

struct TargetViewParams {
  int k = 8;          // views at rest
  int tilted = 0;     // views after those: turned at random, held above the floor
  uint64_t seed = 0;  // drop orientations and yaws
  BinSpec bin;
  Camera camera = OverheadCamera();
  PhysicsOptions physics;
  double max_settle_time = 2.0;  // s simulated per drop at most
  int margin = 4;                // px around the object in the crop
};

// k + tilted views of `object`: view i < k is a drop from a random orientation onto the empty
// bin floor, settled, then turned by a random yaw about its vertical axis; the tilted views
// hold it in a uniformly random orientation just above the floor, anywhere within 0.1 m of the
// bin's centre, as objects lie in a heap (faces turned from the light look darker and bluer or
// redder than the same faces at rest). A pure function of (object, params). Throws
// std::runtime_error on a MuJoCo warning.
std::vector<TargetView> RenderTargetViews(const ObjectModel& object, const TargetViewParams& params,
                                          Renderer& renderer);

// DIR/view_KK_{rgb,mask,depth}.png and DIR/views.json (object name, fx, depth in mm)
void WriteTargetViews(const std::filesystem::path& dir, const std::string& object_name,
                      const std::vector<TargetView>& views);
// reads what WriteTargetViews wrote; throws naming the file on a missing or bad one
std::vector<TargetView> ReadTargetViews(const std::filesystem::path& dir);

}  // namespace mechsearch
