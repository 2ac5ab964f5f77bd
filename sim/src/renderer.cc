#include "mechsearch/sim/renderer.h"

#include <chrono>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>

#include <opencv2/core.hpp>

#include "mechsearch/base/io.h"
#include "mechsearch/sim/scene.h"

namespace mechsearch {

struct Renderer::State {
  EglContext egl;
  mjvScene scene;
  mjvOption option;
  mjrContext context;
  const mjModel* bound = nullptr;
  uint64_t bound_fingerprint = 0;
  std::vector<int> geom_object;
  std::vector<unsigned char> rgb_buffer;
  std::vector<float> depth_buffer;
  std::vector<mjvGeom> all_geoms;

  State() {
    mjv_defaultScene(&scene);
    mjv_defaultOption(&option);
    mjr_defaultContext(&context);
    // only visual geoms (group 0) are drawn; collision hulls sit in group 3
    for (int g = 0; g < mjNGROUP; ++g) option.geomgroup[g] = g == 0;
  }
  ~State() {
    egl.MakeCurrent();
    mjr_freeContext(&context);
    mjv_freeScene(&scene);
  }
};

std::vector<int> GeomObjectIndex(const mjModel* m) {
  std::vector<int> body_object(static_cast<size_t>(m->nbody), -1);
  for (int b = 0; b < m->nbody; ++b) {
    const char* name = m->names + m->name_bodyadr[b];
    if (std::strncmp(name, "obj_", 4) == 0)
      body_object[static_cast<size_t>(b)] = std::atoi(name + 4);
  }
  std::vector<int> out(static_cast<size_t>(m->ngeom), -1);
  for (int g = 0; g < m->ngeom; ++g)
    out[static_cast<size_t>(g)] = body_object[static_cast<size_t>(m->geom_bodyid[g])];
  return out;
}

Renderer::Renderer() : state_(std::make_unique<State>()) {}
Renderer::~Renderer() = default;
Renderer::Renderer(Renderer&&) noexcept = default;
Renderer& Renderer::operator=(Renderer&&) noexcept = default;

const EglContext& Renderer::context() const { return state_->egl; }

namespace {

// what the GPU context and the object index are made from: the meshes, textures, geoms and
// names. A model freed and another allocated at its address (the next heap) must not pass for
// the one bound, whose meshes and object index would then be used for it.
uint64_t ModelFingerprint(const mjModel* m) {
  uint64_t h = kFnvOffset;
  auto add = [&h](const void* data, size_t bytes) {
    h = Fnv1a(std::string_view(static_cast<const char*>(data), bytes), h);
  };
  const int64_t counts[] = {m->ngeom, m->nmesh, m->nmeshvert, m->nmeshface, m->ntex, m->nbody};
  add(counts, sizeof(counts));
  add(m->mesh_vert, sizeof(float) * 3 * static_cast<size_t>(m->nmeshvert));
  add(m->mesh_face, sizeof(int) * 3 * static_cast<size_t>(m->nmeshface));
  add(m->geom_type, sizeof(int) * static_cast<size_t>(m->ngeom));
  add(m->geom_dataid, sizeof(int) * static_cast<size_t>(m->ngeom));
  add(m->geom_bodyid, sizeof(int) * static_cast<size_t>(m->ngeom));
  add(m->names, static_cast<size_t>(m->nnames));
  if (m->ntexdata > 0) add(m->tex_data, static_cast<size_t>(m->ntexdata));
  return h;
}

}  // namespace

void Renderer::Bind(const mjModel* m) {
  State& s = *state_;
  const uint64_t fingerprint = ModelFingerprint(m);
  if (s.bound == m && s.bound_fingerprint == fingerprint) return;
  s.egl.MakeCurrent();
  // scene and GPU buffers follow the model: meshes are uploaded once per model
  mjr_freeContext(&s.context);
  mjv_freeScene(&s.scene);
  mjv_makeScene(m, &s.scene, std::max<int>(1000, 2 * static_cast<int>(m->ngeom) + 100));
  mjr_makeContext(m, &s.context, mjFONTSCALE_50);
  if (s.context.offWidth <= 0) throw std::runtime_error("MuJoCo: offscreen buffer unavailable");
  mjr_setBuffer(mjFB_OFFSCREEN, &s.context);
  s.bound = m;
  s.bound_fingerprint = fingerprint;
  s.geom_object = GeomObjectIndex(m);
}

namespace {

// MuJoCo's near and far clip distances, metres
struct ClipPlanes {
  double near, far;
  explicit ClipPlanes(const mjModel* m)
      : near(static_cast<double>(m->vis.map.znear) * m->stat.extent),
        far(static_cast<double>(m->vis.map.zfar) * m->stat.extent) {}
};

// places MuJoCo's GL camera exactly where the OpenCV camera is, with its principal point
void SetGlCamera(mjvScene& scn, const mjModel* m, const Camera& cam) {
  const auto [near, far] = ClipPlanes(m);
  const Eigen::Vector3d pos = cam.world_from_camera.translation();
  const Eigen::Vector3d forward = cam.world_from_camera.linear().col(2);
  const Eigen::Vector3d up = -cam.world_from_camera.linear().col(1);
  for (int e = 0; e < 2; ++e) {
    mjvGLCamera& gl = scn.camera[e];
    for (int k = 0; k < 3; ++k) {
      gl.pos[k] = static_cast<float>(pos[k]);
      gl.forward[k] = static_cast<float>(forward[k]);
      gl.up[k] = static_cast<float>(up[k]);
    }
    // pixel edges, not centres, bound the frustum
    gl.frustum_near = static_cast<float>(near);
    gl.frustum_far = static_cast<float>(far);
    gl.frustum_top = static_cast<float>(near * (cam.cy + 0.5) / cam.fy);
    gl.frustum_bottom = static_cast<float>(-near * (cam.height - 0.5 - cam.cy) / cam.fy);
    gl.frustum_center = static_cast<float>(near * ((cam.width - 1) / 2.0 - cam.cx) / cam.fx);
  }
}

void CheckCamera(const Camera& cam, const mjrContext& con) {
  if (cam.width <= 0 || cam.height <= 0 || cam.width > con.offWidth || cam.height > con.offHeight) {
    throw std::invalid_argument("camera: image " + std::to_string(cam.width) + "x" +
                                std::to_string(cam.height) + " does not fit the offscreen buffer " +
                                std::to_string(con.offWidth) + "x" + std::to_string(con.offHeight));
  }
  if (!(cam.fx > 0) || std::abs(cam.fx - cam.fy) > 1e-9 * cam.fx) {
    throw std::invalid_argument("camera: MuJoCo renders square pixels only (fx must equal fy)");
  }
}

// ---------------------------------------------------------------- decoding read pixels

// metres from the z-buffer (0 where nothing was hit); GL rows run bottom-up
void DecodeDepth(const std::vector<float>& buffer, const mjModel* m, int w, int h, cv::Mat& depth) {
  const auto [near, far] = ClipPlanes(m);
  depth.create(h, w, CV_32FC1);
  for (int r = 0; r < h; ++r) {
    const float* src = buffer.data() + static_cast<size_t>(h - 1 - r) * w;  // bottom-up
    float* dst = depth.ptr<float>(r);
    for (int c = 0; c < w; ++c)
      dst[c] = src[c] >= 1.0f ? 0.0f : DepthFromZBuffer(src[c], near, far);
  }
}

// scene geom (segmentation id - 1) -> object label (0 for the bin and anything not an object)
std::vector<uint16_t> SceneGeomLabels(const mjvScene& scene, const mjModel* m,
                                      const std::vector<int>& geom_object) {
  std::vector<uint16_t> label(static_cast<size_t>(scene.ngeom) + 1, 0);
  for (int i = 0; i < scene.ngeom; ++i) {
    const mjvGeom& g = scene.geoms[i];
    if (g.objtype == mjOBJ_GEOM && g.objid >= 0 && g.objid < m->ngeom) {
      label[static_cast<size_t>(i) + 1] =
          static_cast<uint16_t>(geom_object[static_cast<size_t>(g.objid)] + 1);
    }
  }
  return label;
}

// object labels from the segmentation colours
void DecodeModal(const std::vector<unsigned char>& buffer, const std::vector<uint16_t>& label,
                 int w, int h, cv::Mat& modal) {
  modal.create(h, w, CV_16UC1);
  for (int r = 0; r < h; ++r) {
    const unsigned char* src = buffer.data() + static_cast<size_t>(h - 1 - r) * w * 3;
    uint16_t* dst = modal.ptr<uint16_t>(r);
    for (int c = 0; c < w; ++c) {
      const unsigned id = src[3 * c] + 256u * src[3 * c + 1] + 65536u * src[3 * c + 2];
      dst[c] = id < label.size() ? label[id] : 0;
    }
  }
}

// the shaded colour, rows flipped to top-down
void CopyRgb(const std::vector<unsigned char>& buffer, int w, int h, cv::Mat& rgb) {
  rgb.create(h, w, CV_8UC3);
  for (int r = 0; r < h; ++r) {
    std::memcpy(rgb.ptr<unsigned char>(r), buffer.data() + static_cast<size_t>(h - 1 - r) * w * 3,
                static_cast<size_t>(w) * 3);
  }
}

}  // namespace

Frame Renderer::Render(const mjModel* m, mjData* d, const Camera& cam, unsigned what) {
  Bind(m);
  State& s = *state_;
  CheckCamera(cam, s.context);
  s.egl.MakeCurrent();
  const int w = cam.width, h = cam.height;
  const mjrRect viewport = {0, 0, w, h};
  s.rgb_buffer.resize(static_cast<size_t>(w) * h * 3);
  s.depth_buffer.resize(static_cast<size_t>(w) * h);
  using Clock = std::chrono::steady_clock;
  auto ms = [](Clock::time_point a, Clock::time_point b) {
    return std::chrono::duration<double, std::milli>(b - a).count();
  };
  Frame frame;
  auto t0 = Clock::now();
  mjvCamera free_cam;
  mjv_defaultCamera(&free_cam);
  mjv_updateScene(m, d, &s.option, nullptr, &free_cam, mjCAT_ALL, &s.scene);
  SetGlCamera(s.scene, m, cam);
  s.scene.flags[mjRND_SHADOW] = 0;
  s.scene.flags[mjRND_REFLECTION] = 0;
  s.scene.flags[mjRND_SKYBOX] = 0;
  frame.timings.scene = ms(t0, Clock::now());

  // pass 1: segmentation colours encode scene-geom ids; its depth buffer is the scene's
  if (what & (kRenderDepth | kRenderModal)) {
    s.scene.flags[mjRND_SEGMENT] = 1;
    s.scene.flags[mjRND_IDCOLOR] = 1;
    t0 = Clock::now();
    mjr_render(viewport, &s.scene, &s.context);
    auto t1 = Clock::now();
    mjr_readPixels((what & kRenderModal) ? s.rgb_buffer.data() : nullptr,
                   (what & kRenderDepth) ? s.depth_buffer.data() : nullptr, viewport, &s.context);
    auto t2 = Clock::now();
    frame.timings.draw += ms(t0, t1);
    frame.timings.readback += ms(t1, t2);
    if (what & kRenderDepth) DecodeDepth(s.depth_buffer, m, w, h, frame.depth);
    if (what & kRenderModal)
      DecodeModal(s.rgb_buffer, SceneGeomLabels(s.scene, m, s.geom_object), w, h, frame.modal);
    frame.timings.decode += ms(t2, Clock::now());
  }

  // pass 2: shaded colour
  if (what & kRenderRgb) {
    s.scene.flags[mjRND_SEGMENT] = 0;
    s.scene.flags[mjRND_IDCOLOR] = 0;
    t0 = Clock::now();
    mjr_render(viewport, &s.scene, &s.context);
    auto t1 = Clock::now();
    mjr_readPixels(s.rgb_buffer.data(), nullptr, viewport, &s.context);
    auto t2 = Clock::now();
    CopyRgb(s.rgb_buffer, w, h, frame.rgb);
    frame.timings.draw += ms(t0, t1);
    frame.timings.readback += ms(t1, t2);
    frame.timings.decode += ms(t2, Clock::now());
  }
  return frame;
}

std::vector<cv::Mat> Renderer::RenderAmodal(const mjModel* m, mjData* d, const Camera& cam) {
  Bind(m);
  State& s = *state_;
  CheckCamera(cam, s.context);
  s.egl.MakeCurrent();
  const int w = cam.width, h = cam.height;
  const mjrRect viewport = {0, 0, w, h};
  s.depth_buffer.resize(static_cast<size_t>(w) * h);
  mjvCamera free_cam;
  mjv_defaultCamera(&free_cam);
  mjv_updateScene(m, d, &s.option, nullptr, &free_cam, mjCAT_ALL, &s.scene);
  SetGlCamera(s.scene, m, cam);
  s.scene.flags[mjRND_SHADOW] = 0;
  s.scene.flags[mjRND_SEGMENT] = 1;
  s.scene.flags[mjRND_IDCOLOR] = 1;
  s.all_geoms.assign(s.scene.geoms, s.scene.geoms + s.scene.ngeom);
  int num_objects = 0;
  for (int o : s.geom_object) num_objects = std::max(num_objects, o + 1);

  // one depth-only pass per object with every other geom removed from the scene
  std::vector<cv::Mat> masks;
  for (int k = 0; k < num_objects; ++k) {
    int n = 0;
    for (const mjvGeom& g : s.all_geoms) {
      if (g.objtype == mjOBJ_GEOM && g.objid >= 0 &&
          s.geom_object[static_cast<size_t>(g.objid)] == k) {
        s.scene.geoms[n++] = g;
      }
    }
    s.scene.ngeom = n;
    cv::Mat mask(h, w, CV_8UC1, cv::Scalar(0));
    if (n > 0) {
      mjr_render(viewport, &s.scene, &s.context);
      mjr_readPixels(nullptr, s.depth_buffer.data(), viewport, &s.context);
      for (int r = 0; r < h; ++r) {
        const float* src = s.depth_buffer.data() + static_cast<size_t>(h - 1 - r) * w;
        unsigned char* dst = mask.ptr<unsigned char>(r);
        for (int c = 0; c < w; ++c) dst[c] = src[c] < 1.0f ? 255 : 0;
      }
    }
    masks.push_back(std::move(mask));
  }
  // put the full scene back
  std::copy(s.all_geoms.begin(), s.all_geoms.end(), s.scene.geoms);
  s.scene.ngeom = static_cast<int>(s.all_geoms.size());
  return masks;
}

}  // namespace mechsearch
