// The grasp tables of an object set, loaded once per object on first use.
#include <stdexcept>

#include "mechsearch/policies/seed_simulator.h"

namespace mechsearch {

GraspTableStore::GraspTableStore(const ObjectSet& set, GraspTableOptions options)
    : set_(set), options_(std::move(options)) {
  for (size_t i = 0; i < set.size(); ++i) index_.emplace(set.summaries()[i].name, i);
}

const GraspTable& GraspTableStore::Get(const std::string& name) const {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (const auto it = tables_.find(name); it != tables_.end()) return *it->second;
  }
  const auto at = index_.find(name);
  if (at == index_.end())
    throw std::invalid_argument("no object '" + name + "' in " + set_.dir().string() +
                                " for its grasp table");
  // computed outside the lock: a pure function of the object and options, so two threads
  // asking at once compute the same table and the first one is kept
  auto table =
      std::make_unique<const GraspTable>(LoadOrComputeGraspTable(set_, at->second, options_));
  std::lock_guard<std::mutex> lock(mutex_);
  return *tables_.emplace(name, std::move(table)).first->second;
}

std::unique_ptr<GraspTableStore> MakeGraspTableStore(const ObjectSet& set, SimulatorMode mode,
                                                     const SeedSimulatorConfig& config,
                                                     const ToolSpec& tools) {
  if (PlanningInputOf(mode) != PlanningInput::kFullState) return nullptr;
  return std::make_unique<GraspTableStore>(set, SeedGraspOptions(config, tools));
}

GraspTableOptions SeedGraspOptions(const SeedSimulatorConfig& config, const ToolSpec& tools) {
  GraspTableOptions o = config.grasps;
  o.jaw.opening = tools.jaw_opening;
  o.cup.radius = tools.cup_radius;
  return o;
}

}  // namespace mechsearch
