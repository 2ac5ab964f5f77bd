#include "mechsearch/evaluation/rollout.h"

#include <cstdio>
#include <stdexcept>

#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "mechsearch/base/io.h"
#include "mechsearch/evaluation/grasp_eval.h"
#include "mechsearch/sim/image_io.h"
#include "mechsearch/study/study.h"

namespace mechsearch {
namespace {

// the executed motion, a colour frame every few simulated steps, while it lives
class MotionVideo {
 public:
  MotionVideo(const RolloutConfig& c, HeapSim& sim, Renderer& renderer) : sim_(sim) {
    if (c.video.empty()) return;
    const Camera& cam = sim.scene().spec.camera;
    const double fps = 1.0 / (c.video_every * sim.model()->opt.timestep);
    if (!writer_.open(c.video.string(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), fps,
                      cv::Size(cam.width, cam.height))) {
      throw std::runtime_error(c.video.string() + ": cannot open a video writer (MJPEG AVI)");
    }
    sim.set_step_observer([this, &renderer, &cam, every = c.video_every] {
      if (++steps_ % every != 0) return;
      const Frame f = renderer.Render(sim_.model(), sim_.data(), cam, kRenderRgb);
      cv::Mat bgr;
      cv::cvtColor(f.rgb, bgr, cv::COLOR_RGB2BGR);
      writer_.write(bgr);
    });
  }
  ~MotionVideo() {
    sim_.set_step_observer({});
    if (writer_.isOpened()) writer_.release();
  }
  MotionVideo(const MotionVideo&) = delete;
  MotionVideo& operator=(const MotionVideo&) = delete;

 private:
  HeapSim& sim_;
  cv::VideoWriter writer_;
  long steps_ = 0;
};

}  // namespace

cv::Mat RolloutPicture(const Observation& obs, const Decision& d, const ActionRecord& r,
                       const std::string& policy, int step) {
  char caption[200];
  std::snprintf(caption, sizeof(caption), "%s action %d: %s on object %d%s q=%.2f -> %s",
                policy.c_str(), step, PrimitiveName(r.primitive), r.object,
                r.on_target ? " (target)" : "", r.quality,
                r.success ? "ok" : (r.reason.empty() ? "failed" : r.reason.c_str()));
  cv::Mat picture = DrawAction(obs, obs.Mask(d.label), d.action, caption);
  // the target's visible part, outlined in yellow on black (when it is not the goal)
  if (obs.target_label > 0 && obs.target_label != d.label) {
    std::vector<std::vector<cv::Point>> outline;
    cv::findContours(obs.Mask(obs.target_label), outline, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
    cv::drawContours(picture, outline, -1, cv::Scalar(0, 0, 0), 4, cv::LINE_AA);
    cv::drawContours(picture, outline, -1, cv::Scalar(255, 230, 0), 2, cv::LINE_AA);
  }
  // a legend for it at the bottom
  const char* legend = r.on_target            ? "target: white (the goal)"
                       : obs.target_label > 0 ? "target: yellow"
                                              : "target: hidden";
  cv::rectangle(picture, {0, picture.rows - 20, 190, 20}, cv::Scalar(0, 0, 0), cv::FILLED);
  cv::putText(picture, legend, {6, picture.rows - 6}, cv::FONT_HERSHEY_SIMPLEX, 0.45,
              cv::Scalar(255, 230, 0), 1, cv::LINE_AA);
  return picture;
}

TrialRecord RunRollout(const ObjectSet& objects, const SimulationConfig& config,
                       const RolloutConfig& c,
                       const std::function<void(int, const ActionRecord&)>& on_action) {
  if (config.trial.perception.mode != PerceptionMode::kOracle)
    throw std::invalid_argument("rollout shows oracle trials: set trial.perception.mode to oracle");
  const std::unique_ptr<SearchPolicy> policy = MakeSearchPolicy(c.policy);
  // the study's heap, from the same start: the settled heap restored
  HeapConfig hc = config.heap;
  hc.num_objects = c.num_objects;
  HeapGenerator generator(objects, hc);
  Renderer renderer;
  const uint64_t heap_seed = BenchHeapSeed(c.seed, c.num_objects, c.heap);
  HeapSim sim(generator.Generate(heap_seed, renderer));
  sim.Restore(sim.Save());
  std::filesystem::create_directories(c.out);
  const std::unique_ptr<GraspTableStore> tables = MakeGraspTableStore(
      objects, config.trial.simulator, config.trial.seed_simulator, config.heap.tools);
  const OwnedPlanners planners = MakeTrialPlanners(config.heap, config.trial, tables.get());
  // each action's picture as it ends
  int step = 0;
  TrialRecord t;
  {
    MotionVideo video(c, sim, renderer);
    t = RunTrial(sim, renderer, *policy, planners.view(), config.trial,
                 TrialSeed(heap_seed, c.policy),
                 [&](const Observation& obs, const Decision& d, const ActionRecord& r) {
                   ++step;
                   if (on_action) on_action(step, r);
                   char name[64];
                   std::snprintf(name, sizeof(name), "action_%02d.png", step);
                   WritePng(c.out / name, RolloutPicture(obs, d, r, c.policy, step));
                 });
  }
  // the study's identity of the trial
  t.policy = c.policy;
  t.num_objects = c.num_objects;
  t.heap_index = c.heap;
  t.heap_seed = heap_seed;
  WriteFileAtomic(c.out / "trial.json", TrialToJson(t).dump(2) + "\n");
  return t;
}

std::string RolloutHeader() {
  char line[128];
  std::snprintf(line, sizeof line, "%4s %-8s %6s %7s %8s %6s  %s\n", "act", "prim", "object",
                "quality", "outcome", "steps", "removed / reason");
  return line;
}

std::string RolloutActionLine(int step, const ActionRecord& r) {
  std::string removed;
  for (size_t i = 0; i < r.removed.size(); ++i)
    removed += std::to_string(r.removed[i]) + ":" + r.removal[i] + " ";
  char head[128];
  std::snprintf(head, sizeof head, "%4d %-8s %6d%s %7.2f %8s %6d  ", step,
                PrimitiveName(r.primitive), r.object, r.on_target ? "*" : " ", r.quality,
                r.success ? "ok" : "failed", r.sim_steps);
  return head + removed + r.reason + "\n";
}

}  // namespace mechsearch
