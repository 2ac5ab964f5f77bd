// A compiled MuJoCo model and its data, owned together (RAII).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <mujoco/mujoco.h>

namespace mechsearch {

struct ModelDeleter {
  void operator()(mjModel* m) const { mj_deleteModel(m); }
};
struct DataDeleter {
  void operator()(mjData* d) const { mj_deleteData(d); }
};
using ModelPtr = std::unique_ptr<mjModel, ModelDeleter>;
using DataPtr = std::unique_ptr<mjData, DataDeleter>;

// compiles MJCF text from memory; throws std::runtime_error with MuJoCo's message.
ModelPtr CompileMjcf(const std::string& xml);

// a model with one data. Move-only.
class World {
 public:
  explicit World(ModelPtr model);
  // compiles MJCF text from memory
  static World FromXml(const std::string& xml) { return World(CompileMjcf(xml)); }

  mjModel* model() { return model_.get(); }
  const mjModel* model() const { return model_.get(); }
  mjData* data() { return data_.get(); }
  const mjData* data() const { return data_.get(); }

  // the MuJoCo warnings raised since the last call, as readable lines (e.g. a full
  // contact buffer); reading them resets the counters
  std::vector<std::string> TakeWarnings();

  // copies qpos/qvel/time from another world of the same model layout
  void CopyStateFrom(const World& other);

 private:
  ModelPtr model_;
  DataPtr data_;
};

// the state mj_step advances and reads besides the model: positions, velocities, actuator
// activations and controls, mocap poses and time. Value type.
struct WorldState {
  std::vector<mjtNum> qpos, qvel, act, ctrl, mocap_pos, mocap_quat;
  mjtNum time = 0;
};

// the state of d
WorldState CaptureState(const mjModel* m, const mjData* d);
// whether a state's sizes are those of a model
bool StateFits(const WorldState& state, const mjModel* m);
// puts a state into d (derived quantities are left for mj_forward); false, with d unchanged,
// when the state's sizes are not the model's
bool ApplyState(const WorldState& state, const mjModel* m, mjData* d);

}  // namespace mechsearch
