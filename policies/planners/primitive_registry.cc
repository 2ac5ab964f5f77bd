// The built-in primitives: each one's planners and its place in the action selection.
#include "mechsearch/policies/primitive_registry.h"

#include <stdexcept>

#include "mechsearch/policies/seed_simulator.h"

namespace mechsearch {

namespace {

// the full-state planners need the objects' grasp tables
const GraspTableStore& TablesOf(const PlannerContext& c) {
  if (!c.tables)
    throw std::invalid_argument("the seed's simulator needs the objects' grasp tables");
  return *c.tables;
}

}  // namespace

const char* SelectionRoleName(SelectionRole role) {
  return role == SelectionRole::kGrasp ? "grasp" : "reposition";
}

PrimitiveRegistry PrimitiveRegistry::Builtin() {
  PrimitiveRegistry r;
  // the two grasps, suction first: a tie in quality keeps suction (the seed says nothing of
  // ties; GraspPreference names the alternatives)
  r.Add({Primitive::kSuction, SelectionRole::kGrasp,
         [](const PlannerContext& c) { return MakeSuctionPlanner(c.tools, c.config); },
         [](const PlannerContext& c) {
           return MakeFullStateSuctionPlanner(TablesOf(c), c.config, c.approach);
         }});
  r.Add({Primitive::kParallelJaw, SelectionRole::kGrasp,
         [](const PlannerContext& c) { return MakeParallelJawPlanner(c.tools, c.config); },
         [](const PlannerContext& c) {
           return MakeFullStateJawPlanner(TablesOf(c), c.config, c.approach);
         }});
  // the push plans on the image in every mode
  r.Add({Primitive::kPush,
         SelectionRole::kReposition,
         [](const PlannerContext& c) { return MakePushPlanner(c.tools, c.config); },
         {}});
  return r;
}

void PrimitiveRegistry::Add(PrimitiveEntry entry) {
  if (Find(entry.primitive))
    throw std::invalid_argument(std::string("primitive '") + PrimitiveName(entry.primitive) +
                                "' is registered twice");
  if (!entry.image_planner)
    throw std::invalid_argument(std::string("primitive '") + PrimitiveName(entry.primitive) +
                                "' has no image planner");
  entries_.push_back(std::move(entry));
}

const PrimitiveEntry* PrimitiveRegistry::Find(Primitive p) const {
  for (const PrimitiveEntry& e : entries_)
    if (e.primitive == p) return &e;
  return nullptr;
}

std::unique_ptr<ActionPlanner> PrimitiveRegistry::MakePlanner(Primitive p,
                                                              const PlannerContext& c) const {
  const PrimitiveEntry* e = Find(p);
  if (!e)
    throw std::invalid_argument(std::string("primitive '") + PrimitiveName(p) +
                                "' is not registered");
  if (c.input == PlanningInput::kFullState && e->state_planner) return e->state_planner(c);
  return e->image_planner(c);
}

const ActionPlanner* PlannerSet::Find(Primitive p) const {
  for (const PlannerSlot& s : slots)
    if (s.planner && s.planner->primitive() == p) return s.planner;
  return nullptr;
}

OwnedPlanners::OwnedPlanners(const ToolSpec& tools, const PlannerConfig& config)
    : OwnedPlanners(
          PrimitiveRegistry::Builtin(),
          PlannerContext{PlanningInput::kImages, tools, config, ApproachCheckConfig{}, nullptr}) {}

OwnedPlanners::OwnedPlanners(const PrimitiveRegistry& primitives, const PlannerContext& context) {
  for (const PrimitiveEntry& e : primitives.entries()) {
    std::unique_ptr<ActionPlanner> planner = primitives.MakePlanner(e.primitive, context);
    // the selection's seeds and lookups go by the planner's own primitive
    if (!planner || planner->primitive() != e.primitive)
      throw std::logic_error(std::string("the factory of primitive '") +
                             PrimitiveName(e.primitive) + "' made " +
                             (planner ? "a planner of another primitive" : "no planner"));
    planners_.emplace_back(e.role, std::move(planner));
  }
}

PlannerSet OwnedPlanners::view() const {
  PlannerSet s;
  s.slots.reserve(planners_.size());
  for (const auto& [role, planner] : planners_) s.slots.push_back({planner.get(), role});
  return s;
}

const ActionPlanner* OwnedPlanners::Find(Primitive p) const {
  for (const auto& [role, planner] : planners_)
    if (planner->primitive() == p) return planner.get();
  return nullptr;
}

std::unique_ptr<ActionPlanner> MakePlanner(Primitive p, const ToolSpec& tools,
                                           const PlannerConfig& config) {
  const ApproachCheckConfig approach;
  return PrimitiveRegistry::Builtin().MakePlanner(
      p, PlannerContext{PlanningInput::kImages, tools, config, approach, nullptr});
}

}  // namespace mechsearch
