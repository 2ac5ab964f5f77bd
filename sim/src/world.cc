#include "mechsearch/sim/world.h"

#include <iterator>
#include <stdexcept>

namespace mechsearch {

ModelPtr CompileMjcf(const std::string& xml) {
  // hand the text to MuJoCo through a virtual file system: no temporary files
  auto vfs = std::make_unique<mjVFS>();
  mj_defaultVFS(vfs.get());
  const char* name = "scene.xml";
  if (mj_addBufferVFS(vfs.get(), name, xml.data(), static_cast<int>(xml.size())) != 0) {
    mj_deleteVFS(vfs.get());
    throw std::runtime_error("MuJoCo: cannot allocate the in-memory scene file");
  }
  char error[1024] = "";
  mjModel* model = mj_loadXML(name, vfs.get(), error, sizeof(error));
  mj_deleteVFS(vfs.get());
  if (!model) throw std::runtime_error(std::string("MuJoCo: scene does not compile: ") + error);
  return ModelPtr(model);
}

World::World(ModelPtr model) : model_(std::move(model)), data_(mj_makeData(model_.get())) {
  if (!data_) throw std::runtime_error("MuJoCo: cannot allocate mjData");
  mj_forward(model_.get(), data_.get());
}

std::vector<std::string> World::TakeWarnings() {
  static const char* const kNames[] = {"near-singular inertia matrix",
                                       "contact buffer full (the arena, sized by nconmax)",
                                       "constraint buffer full (the arena, sized by njmax)",
                                       "bad number in qpos",
                                       "bad number in qvel",
                                       "bad number in qacc",
                                       "bad number in ctrl"};
  static_assert(std::size(kNames) == mjNWARNING, "a name for each of MuJoCo's warnings");
  std::vector<std::string> out;
  for (int i = 0; i < mjNWARNING; ++i) {
    mjWarningStat& w = data_->warning[i];
    if (w.number > 0) {
      out.push_back(std::string("MuJoCo warning: ") + kNames[i] + " (" + std::to_string(w.number) +
                    "x, info " + std::to_string(w.lastinfo) + ")");
      w.number = 0;
    }
  }
  return out;
}

void World::CopyStateFrom(const World& other) {
  if (other.model_->nq != model_->nq || other.model_->nv != model_->nv) {
    throw std::invalid_argument("CopyStateFrom: worlds have different layouts");
  }
  data_->time = other.data_->time;
  mju_copy(data_->qpos, other.data_->qpos, model_->nq);
  mju_copy(data_->qvel, other.data_->qvel, model_->nv);
  mj_forward(model_.get(), data_.get());
}

WorldState CaptureState(const mjModel* m, const mjData* d) {
  WorldState s;
  s.qpos.assign(d->qpos, d->qpos + m->nq);
  s.qvel.assign(d->qvel, d->qvel + m->nv);
  s.act.assign(d->act, d->act + m->na);
  s.ctrl.assign(d->ctrl, d->ctrl + m->nu);
  s.mocap_pos.assign(d->mocap_pos, d->mocap_pos + 3 * m->nmocap);
  s.mocap_quat.assign(d->mocap_quat, d->mocap_quat + 4 * m->nmocap);
  s.time = d->time;
  return s;
}

bool StateFits(const WorldState& s, const mjModel* m) {
  auto fits = [](const std::vector<mjtNum>& v, int n) {
    return v.size() == static_cast<size_t>(n);
  };
  return fits(s.qpos, m->nq) && fits(s.qvel, m->nv) && fits(s.act, m->na) && fits(s.ctrl, m->nu) &&
         fits(s.mocap_pos, 3 * m->nmocap) && fits(s.mocap_quat, 4 * m->nmocap);
}

bool ApplyState(const WorldState& s, const mjModel* m, mjData* d) {
  if (!StateFits(s, m)) return false;
  mju_copy(d->qpos, s.qpos.data(), m->nq);
  mju_copy(d->qvel, s.qvel.data(), m->nv);
  mju_copy(d->act, s.act.data(), m->na);
  mju_copy(d->ctrl, s.ctrl.data(), m->nu);
  mju_copy(d->mocap_pos, s.mocap_pos.data(), 3 * m->nmocap);
  mju_copy(d->mocap_quat, s.mocap_quat.data(), 4 * m->nmocap);
  d->time = s.time;
  return true;
}

}  // namespace mechsearch
