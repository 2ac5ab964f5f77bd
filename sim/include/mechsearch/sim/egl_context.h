// Headless OpenGL through EGL: NVIDIA (device platform) or Mesa (surfaceless), no display.
#pragma once

#include <string>

namespace mechsearch {

// an OpenGL compatibility context made current on the creating thread, with no window
// and no environment variable needed. Picks a hardware EGL device when one exists,
// else Mesa's surfaceless platform (llvmpipe on a CPU-only machine).
// Move-only; one per thread; destroying it releases the context.
class EglContext {
 public:
  // throws std::runtime_error with the failing EGL step when no context can be made
  EglContext();
  ~EglContext();
  EglContext(EglContext&& other) noexcept;
  EglContext& operator=(EglContext&& other) noexcept;
  EglContext(const EglContext&) = delete;
  EglContext& operator=(const EglContext&) = delete;

  // makes this context current on the calling thread
  void MakeCurrent() const;
  // GL_RENDERER, GL_VERSION and which EGL platform was used
  const std::string& renderer() const { return renderer_; }
  const std::string& version() const { return version_; }
  const std::string& platform() const { return platform_; }
  // true for a software rasteriser (llvmpipe, softpipe, swrast)
  bool software() const;

 private:
  void Release() noexcept;
  void* display_ = nullptr;
  void* context_ = nullptr;
  std::string renderer_, version_, platform_;
};

}  // namespace mechsearch
