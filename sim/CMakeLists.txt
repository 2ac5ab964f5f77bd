# sim: MJCF compilation, the MuJoCo world, heap generation, headless EGL rendering.
add_library(mechsearch_sim
  src/camera.cc
  src/dataset.cc
  src/egl_context.cc
  src/action.cc
  src/executor.cc
  src/heap.cc
  src/heap_sim.cc
  src/heap_output.cc
  src/image_io.cc
  src/mjcf.cc
  src/renderer.cc
  src/world.cc
)
target_include_directories(mechsearch_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(mechsearch_sim
  PUBLIC mechsearch_models mujoco::mujoco opencv_core Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE opencv_imgcodecs opencv_imgproc nlohmann_json::nlohmann_json
  PRIVATE mechsearch_warnings OpenGL::EGL OpenGL::OpenGL)
