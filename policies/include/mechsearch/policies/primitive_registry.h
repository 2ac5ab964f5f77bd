// A primitive (suction, parallel jaw, push) as a registered entry, as a search policy is one:
// its planner in each simulator mode and its place in the action selection. The physical
// execution of each primitive is sim's (sim/executor.h: one function per primitive).
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "mechsearch/policies/planner.h"
#include "mechsearch/sim/action_executor.h"
#include "mechsearch/sim/approach_check.h"

namespace mechsearch {

class GraspTableStore;

// where a primitive's actions stand in the seed's action selection (section V)
enum class SelectionRole {
  // planned on every object along the priority list; the preferred of an object's grasps is
  // executed if its quality exceeds the object's threshold t(o)
  kGrasp,
  // planned only when no grasp qualifies, and only by policies that push: the first valid one
  // along the list is executed. SelectAction stops at one more than max_consecutive_pushes in
  // a row; the trial counts the push primitive's actions (Primitive::kPush) toward that limit
  kReposition,
};
const char* SelectionRoleName(SelectionRole role);  // "grasp", "reposition"

// what a planner factory is given. Not owning: `tools`, `config`, `approach` and `tables`
// must outlive the call, and `tables` (when not null) the planner too.
struct PlannerContext {
  PlanningInput input = PlanningInput::kImages;  // what the simulator mode plans from
  const ToolSpec& tools;
  const PlannerConfig& config;
  const ApproachCheckConfig& approach;      // the full-state planners' clear-approach check
  const GraspTableStore* tables = nullptr;  // required by the full-state planners
};

using PlannerFactory = std::function<std::unique_ptr<ActionPlanner>(const PlannerContext&)>;

// one registered primitive. Value type.
struct PrimitiveEntry {
  Primitive primitive = Primitive::kSuction;
  SelectionRole role = SelectionRole::kGrasp;
  // its planner on the rendered observation (required)
  PlannerFactory image_planner;
  // its planner on the simulation's state and the objects' grasp tables, for the modes whose
  // input is PlanningInput::kFullState; empty: the image planner in every mode
  PlannerFactory state_planner;
};

// the primitives a trial plans with, in the order the selection asks them (under
// GraspPreference::kQuality, among grasps of equal quality the first registered is kept).
// Value type: a program copies Builtin() and adds its own; nothing global changes. Const
// methods are thread-safe when the factories are.
class PrimitiveRegistry {
 public:
  PrimitiveRegistry() = default;
  // suction and the parallel jaw (grasps, in this order), then the push (reposition)
  static PrimitiveRegistry Builtin();

  // appends an entry; throws std::invalid_argument for a primitive already registered or a
  // missing image planner
  void Add(PrimitiveEntry entry);
  const std::vector<PrimitiveEntry>& entries() const { return entries_; }
  // the entry of a primitive, or null
  const PrimitiveEntry* Find(Primitive p) const;
  // the planner of `p` for the context's input: the state planner where the input is the full
  // state and the entry has one, else the image planner. Throws std::invalid_argument for a
  // primitive not registered, and (the state planners) for a context without grasp tables.
  std::unique_ptr<ActionPlanner> MakePlanner(Primitive p, const PlannerContext& context) const;

 private:
  std::vector<PrimitiveEntry> entries_;
};

// one planner of a trial and its role (not owned)
struct PlannerSlot {
  const ActionPlanner* planner = nullptr;
  SelectionRole role = SelectionRole::kGrasp;
};

// the planners a policy queries, in selection order (not owned). Value type.
struct PlannerSet {
  std::vector<PlannerSlot> slots;
  // the planner of a primitive, or null
  const ActionPlanner* Find(Primitive p) const;
};

// the planners of a trial, owned: one per registered primitive, in the registry's order.
// Move-only.
class OwnedPlanners {
 public:
  // the built-in primitives' image planners (the physical mode's)
  explicit OwnedPlanners(const ToolSpec& tools = {}, const PlannerConfig& config = {});
  // every primitive of `primitives`, made for `context`; throws std::logic_error for a factory
  // that returns no planner or a planner of another primitive
  OwnedPlanners(const PrimitiveRegistry& primitives, const PlannerContext& context);
  OwnedPlanners(OwnedPlanners&&) noexcept = default;
  OwnedPlanners& operator=(OwnedPlanners&&) noexcept = default;
  OwnedPlanners(const OwnedPlanners&) = delete;
  OwnedPlanners& operator=(const OwnedPlanners&) = delete;
  ~OwnedPlanners() = default;

  PlannerSet view() const;
  // the planner of a primitive, or null
  const ActionPlanner* Find(Primitive p) const;
  size_t size() const { return planners_.size(); }

 private:
  std::vector<std::pair<SelectionRole, std::unique_ptr<ActionPlanner>>> planners_;
};

}  // namespace mechsearch
