// The environment's core: heaps as the study makes them, trials as RunTrial runs them.
#include "episode.h"

#include <chrono>
#include <stdexcept>

#include "mechsearch/policies/oracle.h"

namespace mechsearch::python {
namespace {

// the seed's rule needs a policy only for its thresholds: whether it pushes
class GivenOrder final : public SearchPolicy {
 public:
  explicit GivenOrder(bool pushes) : pushes_(pushes) {}
  bool pushes() const override { return pushes_; }
  std::vector<int> Prioritize(const Observation&, Rng&) const override { return {}; }

 private:
  bool pushes_;
};

HeapConfig SizedHeap(HeapConfig heap, int num_objects) {
  if (num_objects < 1 || num_objects > kMaxHeapObjects) {
    throw std::invalid_argument("num_objects " + std::to_string(num_objects) + " is outside 1.." +
                                std::to_string(kMaxHeapObjects));
  }
  heap.num_objects = num_objects;
  return heap;
}

}  // namespace

Episode::Episode(ObjectSet objects, SimulationConfig config, int num_objects)
    : objects_(std::move(objects)),
      config_(std::move(config)),
      num_objects_(num_objects),
      generator_(objects_, SizedHeap(config_.heap, num_objects)),
      tables_(MakeGraspTableStore(objects_, config_.trial.simulator, config_.trial.seed_simulator,
                                  config_.heap.tools)),
      planners_(MakeTrialPlanners(config_.heap, config_.trial, tables_.get())) {
  config_.heap.num_objects = num_objects;
}

void Episode::Reset(uint64_t heap_seed, uint64_t trial_seed) {
  trial_.reset();
  recognizer_.reset();
  sim_.reset();
  // the heap, exactly as the study generates it
  const auto start = std::chrono::steady_clock::now();
  sim_.emplace(generator_.Generate(heap_seed, renderer_));
  heap_s_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  heap_seed_ = heap_seed;
  // the study starts every policy from the saved settled state: so does the episode
  sim_->Restore(sim_->Save());
  const int target = sim_->scene().heap.target;
  if (config_.trial.perception.mode == PerceptionMode::kRgbd && target >= 0) {
    recognizer_.emplace(MakeTargetRecognizer(sim_->scene().models[static_cast<size_t>(target)],
                                             config_.trial.perception, config_.heap,
                                             DeriveSeed(heap_seed, 55), renderer_));
  }
  trial_ = std::make_unique<SearchTrial>(*sim_, renderer_, config_.trial, trial_seed,
                                         recognizer_ ? &*recognizer_ : nullptr);
}

SearchTrial& Episode::trial() {
  if (!trial_) throw std::logic_error("call reset() first");
  return *trial_;
}

HeapSim& Episode::sim() {
  if (!sim_) throw std::logic_error("call reset() first");
  return *sim_;
}

Action Episode::Plan(Primitive primitive, int label) {
  SearchTrial& t = trial();
  const Observation& obs = t.observation();
  const uint64_t seed = t.decision_seed();
  // the seeds of SelectAction: per object, then per planner; pushes on a stream of their own
  const ActionPlanner* found = planners_.Find(primitive);
  if (!found)
    throw std::invalid_argument(std::string("no planner for primitive '") +
                                PrimitiveName(primitive) + "'");
  const ActionPlanner& planner = *found;
  if (primitive == Primitive::kPush) {
    return planner.Plan(obs, obs.Mask(label),
                        DeriveSeed(seed, 1000003 + static_cast<uint64_t>(label)));
  }
  const uint64_t object_seed = DeriveSeed(seed, static_cast<uint64_t>(label));
  return planner.Plan(obs, obs.Mask(label),
                      DeriveSeed(object_seed, static_cast<uint64_t>(planner.primitive())));
}

Decision Episode::Select(const std::vector<int>& priority, bool pushes) {
  SearchTrial& t = trial();
  const Observation& obs = t.observation();
  return SelectAction(GivenOrder(pushes), config_.trial.search, obs, priority, planners_.view(),
                      t.consecutive_pushes(), t.decision_seed());
}

std::vector<int> Episode::Prioritize(const std::string& policy) {
  SearchTrial& t = trial();
  auto it = policies_.find(policy);
  if (it == policies_.end()) it = policies_.emplace(policy, registry_.Make(policy)).first;
  return it->second->Prioritize(t.observation(), t.policy_rng());
}

cv::Mat Episode::RenderRgb() {
  HeapSim& s = sim();
  return renderer_.Render(s.model(), s.data(), s.scene().spec.camera, kRenderRgb).rgb;
}

}  // namespace mechsearch::python
