// Offscreen rendering of depth, colour and instance masks with MuJoCo over headless EGL.
#pragma once

#include <memory>
#include <vector>

#include <mujoco/mujoco.h>
#include <opencv2/core.hpp>

#include "mechsearch/sim/camera.h"
#include "mechsearch/sim/egl_context.h"

namespace mechsearch {

// what to render in one call
enum RenderWhat : unsigned {
  kRenderDepth = 1u << 0,  // float32 metres, planar z; 0 = no return
  kRenderModal = 1u << 1,  // uint16 instance ids: 0 = background or bin, k + 1 = object k
  kRenderRgb = 1u << 2,    // uint8 RGB
};

// where the time of one Render went, ms (readback waits for the GPU to finish drawing)
struct RenderTimings {
  double scene = 0, draw = 0, readback = 0, decode = 0;
};

struct Frame {
  cv::Mat depth;  // CV_32FC1
  cv::Mat modal;  // CV_16UC1
  cv::Mat rgb;    // CV_8UC3, RGB channel order
  RenderTimings timings;
};

// maps each geom of a compiled heap to its object index (-1 for the bin and tools).
std::vector<int> GeomObjectIndex(const mjModel* m);

// renders one model at a time from any camera. Owns an EGL context (made on the
// constructing thread; use the renderer on that thread only) and MuJoCo's render state.
// Move-only.
class Renderer {
 public:
  Renderer();
  ~Renderer();
  Renderer(Renderer&&) noexcept;
  Renderer& operator=(Renderer&&) noexcept;
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  const EglContext& context() const;

  // uploads a model's meshes; called automatically when the model changes
  void Bind(const mjModel* m);

  // renders the requested images of the current state of d from camera `cam`
  Frame Render(const mjModel* m, mjData* d, const Camera& cam, unsigned what);

  // the amodal mask (CV_8UC1, 255 inside) of each object, rendered alone
  std::vector<cv::Mat> RenderAmodal(const mjModel* m, mjData* d, const Camera& cam);

 private:
  struct State;
  std::unique_ptr<State> state_;
};

// metric planar depth from an OpenGL depth-buffer value
inline float DepthFromZBuffer(float z, double near, double far) {
  return static_cast<float>(near / (1.0 - static_cast<double>(z) * (1.0 - near / far)));
}

}  // namespace mechsearch
