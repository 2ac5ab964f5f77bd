#include "mechsearch/sim/egl_context.h"

#include <cstdio>
#include <stdexcept>
#include <vector>

#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <GL/gl.h>

namespace mechsearch {
namespace {

std::string EglError(const char* step) {
  char buf[96];
  std::snprintf(buf, sizeof(buf), "EGL: %s failed (error 0x%04x)", step, eglGetError());
  return buf;
}

bool HasExtension(const char* list, const std::string& name) {
  if (!list) return false;
  std::string s(list);
  size_t pos = 0;
  while ((pos = s.find(name, pos)) != std::string::npos) {
    size_t end = pos + name.size();
    if ((pos == 0 || s[pos - 1] == ' ') && (end == s.size() || s[end] == ' ')) return true;
    pos = end;
  }
  return false;
}

// a hardware device display (NVIDIA's EGL device platform), or EGL_NO_DISPLAY
EGLDisplay HardwareDeviceDisplay(std::string& platform) {
  const char* client = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
  if (!HasExtension(client, "EGL_EXT_platform_device")) return EGL_NO_DISPLAY;
  auto query_devices =
      reinterpret_cast<PFNEGLQUERYDEVICESEXTPROC>(eglGetProcAddress("eglQueryDevicesEXT"));
  auto query_device_string = reinterpret_cast<PFNEGLQUERYDEVICESTRINGEXTPROC>(
      eglGetProcAddress("eglQueryDeviceStringEXT"));
  auto get_platform_display = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(
      eglGetProcAddress("eglGetPlatformDisplayEXT"));
  if (!query_devices || !query_device_string || !get_platform_display) return EGL_NO_DISPLAY;
  EGLDeviceEXT devices[16];
  EGLint count = 0;
  if (!query_devices(16, devices, &count)) return EGL_NO_DISPLAY;
  // skip Mesa's software device: surfaceless gives the same rasteriser more simply
  for (EGLint i = 0; i < count; ++i) {
    const char* ext = query_device_string(devices[i], EGL_EXTENSIONS);
    if (HasExtension(ext, "EGL_MESA_device_software")) continue;
    EGLDisplay display = get_platform_display(EGL_PLATFORM_DEVICE_EXT, devices[i], nullptr);
    if (display == EGL_NO_DISPLAY) continue;
    EGLint major = 0, minor = 0;
    if (eglInitialize(display, &major, &minor)) {
      platform = "EGL device " + std::to_string(i);
      return display;
    }
  }
  return EGL_NO_DISPLAY;
}

// Mesa's surfaceless platform: works with no display and no GPU
EGLDisplay SurfacelessDisplay(std::string& platform) {
  const char* client = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
  if (!HasExtension(client, "EGL_MESA_platform_surfaceless")) return EGL_NO_DISPLAY;
  auto get_platform_display = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(
      eglGetProcAddress("eglGetPlatformDisplayEXT"));
  if (!get_platform_display) return EGL_NO_DISPLAY;
  EGLDisplay display =
      get_platform_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
  if (display == EGL_NO_DISPLAY) return display;
  EGLint major = 0, minor = 0;
  if (!eglInitialize(display, &major, &minor)) return EGL_NO_DISPLAY;
  platform = "Mesa surfaceless";
  return display;
}

}  // namespace

EglContext::EglContext() {
  // pick the display: hardware device first, then Mesa surfaceless
  EGLDisplay display = HardwareDeviceDisplay(platform_);
  if (display == EGL_NO_DISPLAY) display = SurfacelessDisplay(platform_);
  if (display == EGL_NO_DISPLAY) {
    throw std::runtime_error(
        "EGL: no headless display (neither an EGL device nor Mesa surfaceless); install "
        "libegl1 and libgl1-mesa-dri, or an NVIDIA driver");
  }
  display_ = display;

  // a config for desktop OpenGL; we render into MuJoCo's offscreen framebuffer only
  const EGLint config_attribs[] = {EGL_SURFACE_TYPE,
                                   EGL_PBUFFER_BIT,
                                   EGL_RED_SIZE,
                                   8,
                                   EGL_GREEN_SIZE,
                                   8,
                                   EGL_BLUE_SIZE,
                                   8,
                                   EGL_ALPHA_SIZE,
                                   8,
                                   EGL_DEPTH_SIZE,
                                   24,
                                   EGL_RENDERABLE_TYPE,
                                   EGL_OPENGL_BIT,
                                   EGL_NONE};
  EGLConfig config = nullptr;
  EGLint num_configs = 0;
  if (!eglChooseConfig(display, config_attribs, &config, 1, &num_configs) || num_configs < 1) {
    // surfaceless displays may offer no pbuffer configs: ask for any GL config
    const EGLint any_attribs[] = {EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_NONE};
    if (!eglChooseConfig(display, any_attribs, &config, 1, &num_configs) || num_configs < 1) {
      Release();
      throw std::runtime_error(EglError("eglChooseConfig"));
    }
  }
  if (!eglBindAPI(EGL_OPENGL_API)) {
    Release();
    throw std::runtime_error(EglError("eglBindAPI(OpenGL)"));
  }
  // MuJoCo's legacy renderer (mjr_*) draws with the compatibility profile
  const EGLint context_attribs[] = {EGL_CONTEXT_OPENGL_PROFILE_MASK,
                                    EGL_CONTEXT_OPENGL_COMPATIBILITY_PROFILE_BIT, EGL_NONE};
  context_ = eglCreateContext(display, config, EGL_NO_CONTEXT, context_attribs);
  if (context_ == EGL_NO_CONTEXT) {
    context_ = nullptr;
    Release();
    throw std::runtime_error(EglError("eglCreateContext"));
  }
  MakeCurrent();
  const char* renderer = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
  const char* version = reinterpret_cast<const char*>(glGetString(GL_VERSION));
  renderer_ = renderer ? renderer : "unknown";
  version_ = version ? version : "unknown";
}

EglContext::~EglContext() { Release(); }

EglContext::EglContext(EglContext&& other) noexcept
    : display_(other.display_),
      context_(other.context_),
      renderer_(std::move(other.renderer_)),
      version_(std::move(other.version_)),
      platform_(std::move(other.platform_)) {
  other.display_ = nullptr;
  other.context_ = nullptr;
}

EglContext& EglContext::operator=(EglContext&& other) noexcept {
  if (this != &other) {
    Release();
    std::swap(display_, other.display_);
    std::swap(context_, other.context_);
    renderer_ = std::move(other.renderer_);
    version_ = std::move(other.version_);
    platform_ = std::move(other.platform_);
  }
  return *this;
}

void EglContext::MakeCurrent() const {
  if (!eglMakeCurrent(static_cast<EGLDisplay>(display_), EGL_NO_SURFACE, EGL_NO_SURFACE,
                      static_cast<EGLContext>(context_))) {
    throw std::runtime_error(EglError("eglMakeCurrent"));
  }
}

bool EglContext::software() const {
  return renderer_.find("llvmpipe") != std::string::npos ||
         renderer_.find("softpipe") != std::string::npos ||
         renderer_.find("swrast") != std::string::npos;
}

void EglContext::Release() noexcept {
  // the display stays initialised: EGL reference-counts it per process, and terminating
  // it would break other threads' contexts on the same display
  if (display_ && context_) {
    eglMakeCurrent(static_cast<EGLDisplay>(display_), EGL_NO_SURFACE, EGL_NO_SURFACE,
                   EGL_NO_CONTEXT);
    eglDestroyContext(static_cast<EGLDisplay>(display_), static_cast<EGLContext>(context_));
  }
  context_ = nullptr;
  display_ = nullptr;
}

}  // namespace mechsearch
