// The seed's simulator as a mode (section VI-A: "planners operate on full-state
// information"): grasps are indexed from each object's grasp table by its simulated pose
// (models/grasp_table.h) and executed as wrench-space rollouts (sim/wrench_rollout.h);
// pushes are planned on the rendered depth and executed physically in both modes.
#pragma once

#include <map>
#include <memory>
#include <mutex>
#include <string>

#include <nlohmann/json.hpp>

#include "mechsearch/base/json_fields.h"
#include "mechsearch/models/grasp_table.h"
#include "mechsearch/models/object_set.h"
#include "mechsearch/policies/planner.h"
#include "mechsearch/sim/action_executor.h"
#include "mechsearch/sim/wrench_rollout.h"

namespace mechsearch {

// SimulatorMode (sim/action_executor.h) as JSON: its name
void to_json(nlohmann::json& j, const SimulatorMode& mode);
void from_json(const nlohmann::json& j, SimulatorMode& mode);

// the JSON forms of the seed simulator's parts (the jaw opening and cup radius are not in
// them: they are heap.tools')
MECHSEARCH_DECLARE_JSON(JawModel);
MECHSEARCH_DECLARE_JSON(SuctionModel);
MECHSEARCH_DECLARE_JSON(QualitySampling);
MECHSEARCH_DECLARE_JSON(GraspTableOptions);
MECHSEARCH_DECLARE_JSON(ApproachCheckConfig);
MECHSEARCH_DECLARE_JSON(WrenchRolloutConfig);
void to_json(nlohmann::json& j, const LiftModel& lift);  // "motion" or "force"
void from_json(const nlohmann::json& j, LiftModel& lift);

// the seed simulator's parameters, each with its source in the header of its struct. The
// tables' jaw opening and cup radius are heap.tools' (the same tools in both modes).
struct SeedSimulatorConfig {
  GraspTableOptions grasps;     // the tables (their cache key)
  WrenchRolloutConfig rollout;  // execution, with the approach check
};
MECHSEARCH_DECLARE_JSON(SeedSimulatorConfig);

// the table options of a configuration: its own, with the tools' opening and cup radius
GraspTableOptions SeedGraspOptions(const SeedSimulatorConfig& config, const ToolSpec& tools);

// the grasp tables of an object set, read from its cache (or computed and cached) the first
// time an object is asked for, then kept. Thread-safe; neither copyable nor movable.
class GraspTableStore {
 public:
  GraspTableStore(const ObjectSet& set, GraspTableOptions options);
  GraspTableStore(const GraspTableStore&) = delete;
  GraspTableStore& operator=(const GraspTableStore&) = delete;

  const GraspTableOptions& options() const { return options_; }
  // the table of the set's object `name`; throws std::invalid_argument for a name the set
  // does not hold
  const GraspTable& Get(const std::string& name) const;

 private:
  const ObjectSet& set_;
  GraspTableOptions options_;
  std::map<std::string, size_t> index_;
  mutable std::mutex mutex_;
  mutable std::map<std::string, std::unique_ptr<const GraspTable>> tables_;
};

// the grasp tables a simulator mode needs: a store over `set` in the seed's mode (the tables'
// options from `config` and the tools), null in the physical mode
std::unique_ptr<GraspTableStore> MakeGraspTableStore(const ObjectSet& set, SimulatorMode mode,
                                                     const SeedSimulatorConfig& config,
                                                     const ToolSpec& tools);

// the full-state grasp planners of the seed's simulator. Plan needs obs.state (the
// simulation: RunTrial sets it in the seed's mode) and oracle labels (object index + 1);
// the mask only names the label. Each takes the goal's pose, turns its table into the
// world, keeps the grasps whose approach is within config.max_approach_angle of the camera
// axis and whose straight approach is clear (sim/approach_check.h), and returns the best
// with its table quality. Deterministic; the seed is unused. `tables` must outlive them.
std::unique_ptr<ActionPlanner> MakeFullStateSuctionPlanner(const GraspTableStore& tables,
                                                           const PlannerConfig& config,
                                                           const ApproachCheckConfig& approach);
std::unique_ptr<ActionPlanner> MakeFullStateJawPlanner(const GraspTableStore& tables,
                                                       const PlannerConfig& config,
                                                       const ApproachCheckConfig& approach);

}  // namespace mechsearch
