// mechsearch rollout: one trial of the study, shown action by action (pictures, video)
#include <cstdio>
#include <memory>
#include <stdexcept>

#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "commands.h"
#include "mechsearch/base/io.h"
#include "mechsearch/evaluation/grasp_eval.h"
#include "mechsearch/sim/image_io.h"
#include "mechsearch/study/study.h"

namespace mechsearch::cli {

void RegisterRolloutCommand(CLI::App& app) {
  struct Args {
    std::string policy = "largest-first";
    std::string sizes = "15";
    int heap = 0;
    uint64_t seed = 0;
    std::string objects, out, video, config, simulator = "physical";
    int video_every = 5;
  };
  auto a = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand("rollout",
                                     "Run one policy on one heap of the study and write a picture "
                                     "of every action (what study run runs, shown; oracle "
                                     "perception)");
  cmd->add_option("--policy", a->policy, "Policy: " + PolicyNameList())->capture_default_str();
  AddSizesOption(cmd, a->sizes, "one size: the study's N of the trial");
  cmd->add_option("--heap", a->heap, "Heap index within the study (a trial's heap_index)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_option("--seed", a->seed, "Base seed of the study")->capture_default_str();
  AddObjectsOption(cmd, a->objects);
  AddConfigOption(cmd, a->config);
  AddSimulatorOption(cmd, a->simulator);
  cmd->add_option("--out", a->out, "Folder for action_NN.png and trial.json")->required();
  cmd->add_option(
      "--video", a->video,
      "Also write the executed motion, seen by the overhead camera, to this .avi (MJPEG)");
  cmd->add_option("--video-every", a->video_every,
                  "Simulated steps per video frame (5 = 50 frames/s of simulated time)")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  cmd->callback([a, cmd] {
    ResolveSizesText(cmd, a->sizes);
    const std::unique_ptr<SearchPolicy> policy = MakeSearchPolicy(a->policy);
    const int num_objects = SingleSize(a->sizes, "rollout");
    SimulationConfig config = LoadCommandConfig(a->config);
    if (cmd->count("--simulator") > 0) config.trial.simulator = ParseSimulatorMode(a->simulator);
    if (config.trial.perception.mode != PerceptionMode::kOracle) {
      throw CLI::ValidationError(
          "--config", "rollout shows oracle trials: set trial.perception.mode to oracle");
    }
    const ObjectSet set = OpenObjectSet(a->objects);
    HeapConfig hc = config.heap;
    hc.num_objects = num_objects;
    HeapGenerator generator(set, hc);
    Renderer renderer;
    const uint64_t heap_seed = BenchHeapSeed(a->seed, num_objects, a->heap);
    HeapSim sim(generator.Generate(heap_seed, renderer));
    // the same start as the study: the settled heap restored
    sim.Restore(sim.Save());
    std::filesystem::create_directories(a->out);
    const std::unique_ptr<GraspTableStore> tables = MakeGraspTableStore(
        set, config.trial.simulator, config.trial.seed_simulator, config.heap.tools);
    const OwnedPlanners planners = MakeTrialPlanners(config.heap, config.trial, tables.get());
    // the motion on video: a colour frame every few simulated steps
    cv::VideoWriter video;
    long video_steps = 0;
    const Camera& cam = sim.scene().spec.camera;
    if (!a->video.empty()) {
      const double fps = 1.0 / (a->video_every * sim.model()->opt.timestep);
      if (!video.open(a->video, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), fps,
                      cv::Size(cam.width, cam.height))) {
        throw std::runtime_error(a->video + ": cannot open a video writer (MJPEG AVI)");
      }
      sim.set_step_observer([&, every = a->video_every] {
        if (++video_steps % every != 0) return;
        const Frame f = renderer.Render(sim.model(), sim.data(), cam, kRenderRgb);
        cv::Mat bgr;
        cv::cvtColor(f.rgb, bgr, cv::COLOR_RGB2BGR);
        video.write(bgr);
      });
    }
    int step = 0;
    std::printf("%4s %-8s %6s %7s %8s %6s  %s\n", "act", "prim", "object", "quality", "outcome",
                "steps", "removed / reason");
    TrialRecord t = RunTrial(
        sim, renderer, *policy, planners.view(), config.trial, TrialSeed(heap_seed, a->policy),
        [&](const Observation& obs, const Decision& d, const ActionRecord& r) {
          ++step;
          std::string removed;
          for (size_t i = 0; i < r.removed.size(); ++i) {
            removed += std::to_string(r.removed[i]) + ":" + r.removal[i] + " ";
          }
          std::printf("%4d %-8s %6d%s %7.2f %8s %6d  %s%s\n", step, PrimitiveName(r.primitive),
                      r.object, r.on_target ? "*" : " ", r.quality, r.success ? "ok" : "failed",
                      r.sim_steps, removed.c_str(), r.reason.c_str());
          char caption[200], name[64];
          std::snprintf(caption, sizeof(caption), "%s action %d: %s on object %d%s q=%.2f -> %s",
                        a->policy.c_str(), step, PrimitiveName(r.primitive), r.object,
                        r.on_target ? " (target)" : "", r.quality,
                        r.success ? "ok" : (r.reason.empty() ? "failed" : r.reason.c_str()));
          std::snprintf(name, sizeof(name), "action_%02d.png", step);
          cv::Mat picture = DrawAction(obs, obs.Mask(d.label), d.action, caption);
          // the target's visible part, outlined in yellow on black (when it is not the goal)
          if (obs.target_label > 0 && obs.target_label != d.label) {
            std::vector<std::vector<cv::Point>> outline;
            cv::findContours(obs.Mask(obs.target_label), outline, cv::RETR_EXTERNAL,
                             cv::CHAIN_APPROX_NONE);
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
          WritePng(std::filesystem::path(a->out) / name, picture);
        });
    sim.set_step_observer({});
    if (video.isOpened()) video.release();
    t.policy = a->policy;
    t.num_objects = num_objects;
    t.heap_index = a->heap;
    t.heap_seed = heap_seed;
    WriteFileAtomic(std::filesystem::path(a->out) / "trial.json", TrialToJson(t).dump(2) + "\n");
    std::printf("rollout: %s after %d actions (%s) target %d, %.2f s wall\n", TrialEndName(t.end),
                t.num_actions(), t.reason.c_str(), t.target, t.wall_s);
  });
}

}  // namespace mechsearch::cli
