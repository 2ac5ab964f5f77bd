# sim: MJCF compilation, the MuJoCo world, heap generation, headless EGL rendering, the
# tools and action execution, image and heap files.
mechsearch_add_library(sim
  src/camera.cc
  src/config_json.cc
  src/egl_context.cc
  src/action.cc
  src/action_executor.cc
  src/clear_of_heap.cc
  src/executor.cc
  src/suction_seal.cc
  src/wrench_rollout.cc
  src/approach_check.cc
  src/heap.cc
  src/heap_statistics.cc
  src/heap_sim.cc
  src/heap_store.cc
  src/heap_output.cc
  src/image_io.cc
  src/mjcf.cc
  src/renderer.cc
  src/world.cc
)
target_link_libraries(mechsearch_sim
  PUBLIC mechsearch_models mujoco::mujoco opencv_core Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE opencv_imgcodecs opencv_imgproc OpenGL::EGL OpenGL::OpenGL)
