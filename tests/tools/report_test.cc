// The study report: statistics from trial lines, the seed's findings, and the plots.
#include <cstdlib>
#include <functional>
#include <set>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "../support/mujoco_test.h"
#include "mechsearch/base/io.h"
#include "mechsearch/profile/profile.h"
#include "mechsearch/report/compare.h"
#include "mechsearch/report/plot.h"
#include "mechsearch/report/report.h"
#include "mechsearch/sim/image_io.h"
#include "mechsearch/study/study.h"

namespace mechsearch {
namespace {

TrialRecord Trial(const std::string& policy, int n, int heap, bool success, int actions,
                  TrialEnd end = TrialEnd::kSuccess) {
  TrialRecord t;
  t.policy = policy;
  t.num_objects = n;
  t.heap_index = heap;
  t.success = success;
  t.end = success ? TrialEnd::kSuccess : end;
  for (int i = 0; i < actions; ++i) {
    ActionRecord a;
    a.primitive = i % 3 == 2 ? Primitive::kParallelJaw : Primitive::kSuction;
    t.actions.push_back(a);
  }
  return t;
}

// a run folder with the given trials
// (simulator: when given, the manifest holds a configuration of that simulator mode)
std::filesystem::path RunFolder(const std::string& name, const std::vector<TrialRecord>& trials,
                                int heaps, const std::string& simulator = "",
                                const std::string& perception = "oracle") {
  const auto dir = testing::TempDir(name);
  nlohmann::json manifest = {{"policies", {"random", "largest-first"}},
                             {"sizes", {10, 15, 20}},
                             {"heaps", heaps},
                             {"shard", {{"index", 0}, {"count", 1}}},
                             {"search",
                              {{"t_thresh", 0.15},
                               {"t_high", 0.3},
                               {"max_consecutive_pushes", 3},
                               {"actions_per_object", 2}}}};
  if (!simulator.empty())
    manifest["config"]["trial"] = {{"simulator", simulator},
                                   {"perception", {{"mode", perception}}},
                                   {"search", manifest["search"]}};
  WriteFileAtomic(dir / "run.json", manifest.dump());
  std::string lines;
  for (const TrialRecord& t : trials) lines += TrialToJson(t).dump() + "\n";
  WriteFileAtomic(dir / "trials.jsonl", lines);
  WriteFileAtomic(dir / "sessions.jsonl", R"({"wall_s": 10.0, "workers": 2, "code_version": "abc"})"
                                          "\n");
  return dir;
}

TEST(StudyReport, SuccessRateAndMeanActionsWithStandardErrorOverSuccesses) {
  std::vector<TrialRecord> trials;
  // random at N=10: successes after 2, 4 and 6 actions, one failure after 9 (ignored by the mean)
  trials.push_back(Trial("random", 10, 0, true, 2));
  trials.push_back(Trial("random", 10, 1, true, 4));
  trials.push_back(Trial("random", 10, 2, true, 6));
  trials.push_back(Trial("random", 10, 3, false, 9, TrialEnd::kNoAction));
  trials.push_back(Trial("largest-first", 10, 0, false, 0, TrialEnd::kHeapFailed));
  const StudyReport r = SummarizeStudy(RunFolder("report_stats", trials, 4));
  const PolicyStats* s = r.Find("random", 10);
  ASSERT_NE(s, nullptr);
  EXPECT_EQ(s->trials, 4);
  EXPECT_EQ(s->successes, 3);
  EXPECT_DOUBLE_EQ(s->success_rate, 0.75);
  EXPECT_DOUBLE_EQ(s->mean_actions, 4.0);
  EXPECT_NEAR(s->se_actions, 2.0 / std::sqrt(3.0), 1e-12);  // sample sd 2 over sqrt(3)
  EXPECT_EQ(s->ends.at("no_action"), 1);
  EXPECT_EQ(s->suction + s->jaw, 21);
  EXPECT_EQ(s->jaw, 0 + 1 + 2 + 3);
  // the failed heap is counted, not a trial
  EXPECT_EQ(r.heaps_failed, 1);
  EXPECT_EQ(r.Find("largest-first", 10)->trials, 0);
  EXPECT_EQ(r.trials_present, 5);
  EXPECT_EQ(r.trials_expected, 2 * 3 * 4);
  EXPECT_DOUBLE_EQ(r.wall_s, 10.0);
  EXPECT_EQ(r.code_versions, std::vector<std::string>{"abc"});
}

TEST(StudyReport, AShardOfAnUnevenSplitExpectsItsOwnTrials) {
  // 5 heaps x 3 sizes = 15 units; shard 1/4 holds units 1, 5, 9, 13: 4 units x 2 policies
  const std::vector<TrialRecord> trials = {Trial("random", 15, 0, true, 2)};
  const auto dir = RunFolder("report_shard", trials, 5);
  nlohmann::json manifest = nlohmann::json::parse(ReadFile(dir / "run.json"));
  manifest["shard"] = {{"index", 1}, {"count", 4}};
  WriteFileAtomic(dir / "run.json", manifest.dump());
  const StudyReport r = SummarizeStudy(dir);
  EXPECT_EQ(r.trials_expected, 8);
  EXPECT_EQ(r.trials_expected, ShardTrialCount(5, 3, 2, 1, 4));
  manifest["shard"] = {{"index", 3}, {"count", 4}};  // units 3, 7, 11: 3 x 2
  WriteFileAtomic(dir / "run.json", manifest.dump());
  EXPECT_EQ(SummarizeStudy(dir).trials_expected, 6);
}

TEST(StudyReport, FindingsAreCheckedAgainstTheFigures) {
  std::vector<TrialRecord> trials;
  // random needs more actions than largest-first, both grow linearly with N
  for (int n : {10, 15, 20}) {
    for (int h = 0; h < 40; ++h) {
      trials.push_back(Trial("random", n, h, true, n / 2 + h % 2));
      trials.push_back(Trial("largest-first", n, h, true, n / 5 + h % 2));
    }
  }
  const StudyReport r = SummarizeStudy(RunFolder("report_findings", trials, 40));
  bool saw_linear = false, saw_success = false;
  for (const Finding& f : r.findings) {
    if (f.claim.find("linearly") != std::string::npos) {
      saw_linear = true;
      EXPECT_EQ(f.verdict, Verdict::kHolds) << f.evidence;
    }
    if (f.claim.find("85%") != std::string::npos) {
      saw_success = true;
      // 40 of 40 is 100%, but its exact interval [91.2%, 100%] overlaps 85-97%
      EXPECT_EQ(f.verdict, Verdict::kCannotTell) << f.evidence;
      EXPECT_GT(f.heaps_to_decide, 40) << f.evidence;
    }
  }
  EXPECT_TRUE(saw_linear);
  EXPECT_TRUE(saw_success);
  // the page and its plots are written
  const auto out = testing::TempDir("report_page");
  WriteStudyReport(r, out, {"command: test"});
  const std::string md = ReadFile(out / "report.md");
  EXPECT_NE(md.find("Table I"), std::string::npos);
  EXPECT_NE(md.find("11.26"), std::string::npos);  // the seed's Random figure beside ours
  EXPECT_NE(md.find("100.0% [91.2, 100.0]"), std::string::npos);  // success with its interval
  EXPECT_NE(md.find("cannot tell with these trials"), std::string::npos);
  // the JSON carries the intervals and verdicts too
  const nlohmann::json j = nlohmann::json::parse(ReadFile(out / "report.json"));
  EXPECT_NEAR(j.at("stats").at(0).at("success_ci").at(0).get<double>(), std::pow(0.025, 1.0 / 40),
              1e-6);
  int cannot_tell = 0;
  for (const nlohmann::json& f : j.at("findings"))
    cannot_tell += f.at("verdict") == "cannot tell with these trials";
  EXPECT_EQ(cannot_tell, 1);  // the success range
  EXPECT_EQ(ReadPng(out / "fig4a_mean_actions.png").cols, 960);
  EXPECT_EQ(ReadPng(out / "fig4b_cumulative_n15.png").rows, 620);
}

TEST(StudyReport, ARestrictionToSomeHeapsCountsOnlyTheirTrials) {
  const std::vector<TrialRecord> trials = {Trial("random", 10, 0, true, 2),
                                           Trial("random", 10, 1, true, 8),
                                           Trial("random", 15, 0, true, 5)};
  const auto dir = RunFolder("report_filter", trials, 2);
  const std::set<std::pair<int, int>> only = {{10, 1}};
  const StudyReport r = SummarizeStudy(dir, &only);
  EXPECT_EQ(r.trials_present, 1);
  EXPECT_DOUBLE_EQ(r.Find("random", 10)->mean_actions, 8.0);
  EXPECT_EQ(r.Find("random", 15)->trials, 0);
  EXPECT_EQ(SummarizeStudy(dir).heaps.size(), 3u);
  // a killed invocation's heartbeat counts, with or without finished sessions
  std::filesystem::remove(dir / "sessions.jsonl");
  WriteFileAtomic(dir / "session.json", R"({"wall_s": 7.5, "workers": 2, "code_version": "k"})");
  const StudyReport killed = SummarizeStudy(dir);
  EXPECT_DOUBLE_EQ(killed.wall_s, 7.5);
  EXPECT_EQ(killed.code_versions, std::vector<std::string>{"k"});
}

// rewrites a run folder's manifest with `change` applied
void ChangeManifest(const std::filesystem::path& dir,
                    const std::function<void(nlohmann::json&)>& change) {
  nlohmann::json m = nlohmann::json::parse(ReadFile(dir / "run.json"));
  change(m);
  WriteFileAtomic(dir / "run.json", m.dump());
}

// a run of the seed's two policies and one of another policy on the same four heaps at N = 15
struct TwoRuns {
  std::filesystem::path seed_policies, other_policy;
};
TwoRuns RunsOfTheSameHeaps(const std::string& name) {
  std::vector<TrialRecord> a, b;
  for (int h = 0; h < 4; ++h) {
    a.push_back(Trial("random", 15, h, true, 6));
    a.push_back(Trial("largest-first", 15, h, true, 4));
    b.push_back(Trial("occluders-first", 15, h, h < 3, 2, TrialEnd::kNoAction));
  }
  for (auto* trials : {&a, &b})
    for (TrialRecord& t : *trials) t.heap_seed = 100 + static_cast<uint64_t>(t.heap_index);
  TwoRuns runs{RunFolder(name + "_a", a, 4, "seed"), RunFolder(name + "_b", b, 4, "seed")};
  ChangeManifest(runs.seed_policies, [](nlohmann::json& m) { m["sizes"] = {15}; });
  ChangeManifest(runs.other_policy, [](nlohmann::json& m) {
    m["sizes"] = {15};
    m["policies"] = {"occluders-first"};
    m["config"]["trial"]["new_key"] = 1;  // set by a newer version only
  });
  return runs;
}

TEST(StudyReport, PoliciesOfAnotherRunOfTheSameHeapsJoinTheTables) {
  const TwoRuns runs = RunsOfTheSameHeaps("report_join");
  StudyReport r = SummarizeStudy(runs.seed_policies);
  const std::vector<std::string> lines = AddPoliciesOf(r, SummarizeStudy(runs.other_policy));
  EXPECT_EQ(r.policies, (std::vector<std::string>{"random", "largest-first", "occluders-first"}));
  const PolicyStats* s = r.Find("occluders-first", 15);
  ASSERT_NE(s, nullptr);
  EXPECT_EQ(s->trials, 4);
  EXPECT_DOUBLE_EQ(s->success_rate, 0.75);
  EXPECT_EQ(r.trials_present, 12);
  EXPECT_EQ(r.trials_expected, 12);
  EXPECT_DOUBLE_EQ(r.wall_s, 20.0);  // both runs' invocations
  // the provenance names the key only the added run sets
  bool named = false;
  for (const std::string& l : lines) named = named || l.find("config.trial.new_key") != l.npos;
  EXPECT_TRUE(named);
  // the seed's findings are about its policies only: the new one's 75% is not "outside"
  for (const Finding& f : r.findings) {
    EXPECT_EQ(f.evidence.find("Occluders-First"), std::string::npos) << f.claim;
  }
  // the page shows it in Table I, beside the human's reference row
  const auto out = testing::TempDir("report_join_page");
  WriteStudyReport(r, out, lines);
  const std::string md = ReadFile(out / "report.md");
  EXPECT_NE(md.find("| Occluders-First | 75.0% [19.4, 99.4] | 2.00 +- 0.00 [2.00, 2.00] | - | - |"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("| *Human supervisor (seed, physical robot, its own heaps)* | - | - | *98%* | "
                    "*3.06* |"),
            std::string::npos)
      << md;
}

TEST(StudyReport, APolicyRunAtOneSizeInEachOfTwoRunsJoinsAsOnePolicy) {
  // the first run: random and largest-first at N = 10 and 15, largest-first's N = 15 not run
  std::vector<TrialRecord> a, b;
  for (int h = 0; h < 2; ++h) {
    a.push_back(Trial("random", 10, h, true, 5));
    a.push_back(Trial("random", 15, h, true, 7));
    a.push_back(Trial("largest-first", 10, h, true, 3));
    b.push_back(Trial("largest-first", 15, h, h == 0, 4, TrialEnd::kNoAction));
  }
  for (auto* trials : {&a, &b})
    for (TrialRecord& t : *trials) t.heap_seed = 100 + static_cast<uint64_t>(t.heap_index);
  const auto first = RunFolder("report_join_sizes_a", a, 2, "seed");
  const auto second = RunFolder("report_join_sizes_b", b, 2, "seed");
  ChangeManifest(first, [](nlohmann::json& m) { m["sizes"] = {10, 15}; });
  ChangeManifest(second, [](nlohmann::json& m) {
    m["sizes"] = {15};
    m["policies"] = {"largest-first"};
  });
  StudyReport r = SummarizeStudy(first);
  EXPECT_EQ(r.trials_expected, 8);
  AddPoliciesOf(r, SummarizeStudy(second));
  EXPECT_EQ(r.policies, (std::vector<std::string>{"random", "largest-first"}));
  ASSERT_NE(r.Find("largest-first", 15), nullptr);
  EXPECT_EQ(r.Find("largest-first", 15)->trials, 2);
  EXPECT_DOUBLE_EQ(r.Find("largest-first", 15)->success_rate, 0.5);
  EXPECT_EQ(r.Find("largest-first", 10)->trials, 2);
  EXPECT_EQ(r.trials_present, 8);
  EXPECT_EQ(r.trials_expected, 8);  // the empty entry was expected by both runs
  // listed by policy, then size
  ASSERT_EQ(r.stats.size(), 4u);
  EXPECT_EQ(r.stats[2].policy, "largest-first");
  EXPECT_EQ(r.stats[2].num_objects, 10);
  EXPECT_EQ(r.stats[3].num_objects, 15);
}

TEST(StudyReport, ARunOfOtherHeapsOrAnotherConfigurationIsRefusedAndChangesNothing) {
  auto refused = [](const std::string& name, const std::function<void(nlohmann::json&)>& change,
                    const std::string& why) {
    const TwoRuns runs = RunsOfTheSameHeaps(name);
    ChangeManifest(runs.other_policy, change);
    StudyReport r = SummarizeStudy(runs.seed_policies);
    try {
      AddPoliciesOf(r, SummarizeStudy(runs.other_policy));
      ADD_FAILURE() << "joined: " << why;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(why), std::string::npos) << e.what();
    }
    EXPECT_EQ(r.policies.size(), 2u);
    EXPECT_EQ(r.trials_present, 8);
  };
  refused(
      "report_join_seed", [](nlohmann::json& m) { m["seed"] = 7; }, "seed");
  refused(
      "report_join_heaps", [](nlohmann::json& m) { m["heaps"] = 5; }, "heaps");
  refused(
      "report_join_size", [](nlohmann::json& m) { m["sizes"] = {20}; }, "heap size 20");
  refused(
      "report_join_value",
      [](nlohmann::json& m) { m["config"]["trial"]["search"]["t_high"] = 0.5; },
      "config.trial.search.t_high");
  refused(
      "report_join_sim", [](nlohmann::json& m) { m["config"]["trial"]["simulator"] = "physical"; },
      "simulator");
  // a policy both runs hold at the same size (the trials say largest-first at N = 15)
  {
    const TwoRuns runs = RunsOfTheSameHeaps("report_join_twice");
    std::vector<TrialRecord> b;
    for (int h = 0; h < 4; ++h) b.push_back(Trial("largest-first", 15, h, true, 2));
    for (TrialRecord& t : b) t.heap_seed = 100 + static_cast<uint64_t>(t.heap_index);
    std::string lines;
    for (const TrialRecord& t : b) lines += TrialToJson(t).dump() + "\n";
    WriteFileAtomic(runs.other_policy / "trials.jsonl", lines);
    ChangeManifest(runs.other_policy, [](nlohmann::json& m) { m["policies"] = {"largest-first"}; });
    StudyReport r = SummarizeStudy(runs.seed_policies);
    try {
      AddPoliciesOf(r, SummarizeStudy(runs.other_policy));
      ADD_FAILURE() << "joined a policy twice";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("largest-first at N = 15 is in both runs"),
                std::string::npos)
          << e.what();
    }
    EXPECT_EQ(r.trials_present, 8);
  }
  // the same manifest, but a heap made from another seed
  const TwoRuns runs = RunsOfTheSameHeaps("report_join_heap_seed");
  std::vector<TrialRecord> b;
  for (int h = 0; h < 4; ++h) {
    b.push_back(Trial("occluders-first", 15, h, true, 2));
    b.back().heap_seed = h == 2 ? 999 : 100 + static_cast<uint64_t>(h);
  }
  std::string lines;
  for (const TrialRecord& t : b) lines += TrialToJson(t).dump() + "\n";
  WriteFileAtomic(runs.other_policy / "trials.jsonl", lines);
  StudyReport r = SummarizeStudy(runs.seed_policies);
  EXPECT_THROW(AddPoliciesOf(r, SummarizeStudy(runs.other_policy)), std::invalid_argument);
  EXPECT_EQ(r.policies.size(), 2u);
}

TEST(StudyReport, TwoSimulatorModesOnTheSameHeapsAreShownSideBySideWithTheSeed) {
  std::vector<TrialRecord> seed_mode, physical;
  for (int h = 0; h < 4; ++h) {
    seed_mode.push_back(Trial("random", 15, h, true, 3));
    physical.push_back(Trial("random", 15, h, h < 2, 7, TrialEnd::kStepLimit));
  }
  // the physical run has two more heaps, left out of the side-by-side table
  physical.push_back(Trial("random", 15, 4, true, 1));
  physical.push_back(Trial("random", 15, 5, true, 1));
  const StudyReport a = SummarizeStudy(RunFolder("report_mode_seed", seed_mode, 4, "seed"));
  const StudyReport b = SummarizeStudy(RunFolder("report_mode_physical", physical, 6, "physical"));
  EXPECT_EQ(a.simulator, "seed");
  EXPECT_EQ(b.simulator, "physical");
  // a manifest from before the mode existed is the physical simulator's
  EXPECT_EQ(SummarizeStudy(RunFolder("report_mode_old", seed_mode, 4)).simulator, "physical");
  // the report of the physical run, compared with the seed run on the seed run's heaps
  const StudyReport b_same =
      SummarizeStudy(RunFolder("report_mode_physical", physical, 6, "physical"), &a.heaps);
  const auto out = testing::TempDir("report_mode_page");
  WriteStudyReport(b, out, {"command: test"}, &a, &b_same);
  const std::string md = ReadFile(out / "report.md");
  EXPECT_NE(md.find("The seed, our physical simulator and our seed simulator side by side"),
            std::string::npos)
      << md;
  // Random at N = 15: the seed's 88.8% and 11.26; ours physical (on the seed run's four
  // heaps) 50% in 7, seed-mode 100% in 3; the physical failures are step limits
  EXPECT_NE(md.find("| Random | 15 | 88.8% | 11.26 +- 0.15 | 4 | 50.0% [6.8, 93.2] | 7.00 +- 0.00 "
                    "| 4 | 100.0% [39.8, 100.0] | 3.00 +- 0.00 |"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("| 0 / 0 / 0 / 2 | 0 / 0 / 0 / 0 |"), std::string::npos) << md;
  EXPECT_NE(md.find("simulator: physical"), std::string::npos);
  // Fig. 4A of both, side by side
  EXPECT_NE(md.find("fig4a_both_simulators.png"), std::string::npos);
  EXPECT_EQ(ReadPng(out / "fig4a_both_simulators.png").cols, 2 * 960);
}

TEST(StudyReport, OracleAndRgbdRunsOnTheSameHeapsShowTheGap) {
  std::vector<TrialRecord> oracle, rgbd;
  for (int h = 0; h < 4; ++h) {
    oracle.push_back(Trial("random", 15, h, true, 4));
    rgbd.push_back(Trial("random", 15, h, h < 3, 5));
  }
  const StudyReport a = SummarizeStudy(RunFolder("report_oracle", oracle, 4, "physical"));
  const StudyReport b =
      SummarizeStudy(RunFolder("report_rgbd", rgbd, 4, "physical", "rgbd"), &a.heaps);
  ASSERT_EQ(b.perception, "rgbd");
  const auto out = testing::TempDir("report_perception_page");
  WriteStudyReport(a, out, {"command: test"}, &b, &a);
  const std::string md = ReadFile(out / "report.md");
  // 100% in 4 actions against 75% in 5: 25 points and 25% more actions
  EXPECT_NE(md.find("| Random | 15 | 4 | 100.0% [39.8, 100.0] | 4.00 +- 0.00 | 4 | 75.0% [19.4, "
                    "99.4] | 5.00 +- 0.00 | -25.0 | +25% |"),
            std::string::npos)
      << md;
}

TEST(StudyReport, AFolderThatIsNotARunIsRefusedByName) {
  const auto dir = testing::TempDir("report_not_a_run");
  try {
    SummarizeStudy(dir);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("run.json"), std::string::npos);
  }
}

TEST(LinePlot, TicksAreRoundAndCoverTheRange) {
  EXPECT_EQ(NiceTicks(0, 10, 5), (std::vector<double>{0, 2, 4, 6, 8, 10}));
  const std::vector<double> t = NiceTicks(0.13, 0.91, 4);
  EXPECT_LE(t.front(), 0.2 + 1e-12);
  EXPECT_GE(t.back(), 0.8 - 1e-12);
  for (size_t i = 1; i < t.size(); ++i) EXPECT_NEAR(t[i] - t[i - 1], 0.2, 1e-12);
}

PlotSeries Series(const std::string& label, std::vector<double> x, std::vector<double> y) {
  PlotSeries s;
  s.label = label, s.x = std::move(x), s.y = std::move(y);
  return s;
}

TEST(LinePlot, ABandIsShadedBetweenItsBoundsAndMustMatchTheSeries) {
  PlotSpec spec;
  PlotSeries s = Series("band", {0, 10}, {5, 5});
  s.markers = false;
  s.band_low = {0, 0}, s.band_high = {10, 10};
  const cv::Mat shaded = DrawLinePlot(spec, {s});
  s.band_low.clear(), s.band_high.clear();
  const cv::Mat plain = DrawLinePlot(spec, {s});
  // the band tints the area away from the line, which stays drawn on top
  cv::Mat diff;
  cv::absdiff(shaded, plain, diff);
  cv::cvtColor(diff, diff, cv::COLOR_BGR2GRAY);
  EXPECT_GT(cv::countNonZero(diff), 20000);
  s.band_low = {0};
  s.band_high = {1};
  EXPECT_THROW(DrawLinePlot(spec, {s}), std::invalid_argument);
}

TEST(LinePlot, DrawsSeriesAndRejectsMismatchedSizes) {
  PlotSpec spec;
  spec.title = "t";
  const cv::Mat img =
      DrawLinePlot(spec, {Series("a", {1, 2, 3}, {1, 4, 9}), Series("b", {1, 2, 3}, {2, 3, 4})});
  EXPECT_EQ(img.size(), cv::Size(960, 620));
  // something other than white, grey and black was drawn: the second series' colour
  cv::Mat channels[3];
  cv::split(img, channels);
  EXPECT_GT(cv::countNonZero(channels[0] != channels[2]), 100);
  EXPECT_THROW(DrawLinePlot(spec, {Series("bad", {1, 2}, {1})}), std::invalid_argument);
}

}  // namespace
}  // namespace mechsearch

namespace mechsearch {
namespace {

class ProfileTest : public testing::MujocoTest {};

TEST_F(ProfileTest, EveryPhaseIsTimedAndMujocoTimersSplitTheStep) {
  ProfileConfig config;
  config.num_objects = 4;
  config.heaps = 1;
  const ProfileResult r = RunProfile(testing::SmallObjectSet(), config);
  EXPECT_EQ(r.heaps, 1);
  EXPECT_GT(r.steps_heap, 0);
  EXPECT_GT(r.peak_rss_kb, 0);
  std::set<std::string> names;
  double step = 0, parts = 0, collision = 0, collision_parts = 0;
  for (const PhaseCost& p : r.phases) {
    names.insert(p.name);
    EXPECT_FALSE(p.ms.empty()) << p.name;
    if (p.name == "heap: mj_step (all)") step = p.total_ms;
    if (p.name == "heap:   collision (broad + narrow)") collision = p.total_ms;
    // the step's parts one level in; collision's own two a level further
    if (p.group == "mujoco" && p.name.rfind("heap:    ", 0) == 0) {
      collision_parts += p.total_ms;
    } else if (p.group == "mujoco" && p.name.rfind("heap:  ", 0) == 0) {
      parts += p.total_ms;
    }
  }
  for (const char* n :
       {"heap: model compile", "heap: drop + settle steps", "heap:   collision (broad + narrow)",
        "heap:     broad phase", "heap:     narrow phase", "heap:   constraint solve",
        "heap:   advance (integrator)"}) {
    EXPECT_TRUE(names.count(n)) << n;
  }
  EXPECT_GT(collision_parts, 0);
  EXPECT_LE(collision_parts, collision * 1.01);
  // MuJoCo's sub-timers run inside the step: they add up to no more than it. How much of it
  // they cover is a timing (a loaded machine preempts the thread between them), not checked
  EXPECT_GT(step, 0);
  EXPECT_GT(parts, 0);
  EXPECT_LE(parts, step * 1.01);
  EXPECT_NE(ProfileTable(r).find("share"), std::string::npos);
}

TEST_F(ProfileTest, TheSeedsSimulatorIsProfiledAndItsFullStatePlannersAreNotRetimed) {
  ProfileConfig config;
  config.num_objects = 4;
  config.heaps = 1;
  config.trial.simulator = SimulatorMode::kSeed;
  const ProfileResult r = RunProfile(testing::SmallObjectSet(), config);
  std::set<std::string> names;
  for (const PhaseCost& p : r.phases) names.insert(p.name);
  // the planners' cost is in the rollout's selection; only the push planner, on the image,
  // is timed again on the observation
  EXPECT_TRUE(names.count("rollout: select (all planner calls)"));
  EXPECT_TRUE(names.count("  detail: plan push (one object)"));
  EXPECT_FALSE(names.count("  detail: plan suction (one object)"));
}

}  // namespace
}  // namespace mechsearch

namespace mechsearch {
namespace {

TEST(PolicyStats, SolvedWithinCountsSuccessesUpToKActionsOverAllTrials) {
  PolicyStats s;
  s.trials = 4;
  s.success_actions = {2, 5, 7};  // ascending, as the report keeps them
  EXPECT_DOUBLE_EQ(s.SolvedWithin(1), 0.0);
  EXPECT_DOUBLE_EQ(s.SolvedWithin(5), 0.5);
  EXPECT_DOUBLE_EQ(s.SolvedWithin(10), 0.75);
  s.trials = 0;
  EXPECT_DOUBLE_EQ(s.SolvedWithin(10), 0.0);
}

CompareConfig Sides(std::vector<std::filesystem::path> a, std::vector<std::filesystem::path> b,
                    const std::string& baseline = "") {
  CompareConfig c;
  c.a = std::move(a), c.b = std::move(b), c.baseline = baseline;
  return c;
}

TEST(CompareStudies, PairsTheSharedHeapsAndCountsIdenticalTrials) {
  // before: heaps 0-3 solved in 4 actions, heap 4 failed; after: heaps 0-2 the same trials,
  // heap 3 failed, heap 4 solved in 2, heap 5 only in after (not shared)
  std::vector<TrialRecord> before, after;
  for (int h = 0; h < 4; ++h) before.push_back(Trial("random", 15, h, true, 4));
  before.push_back(Trial("random", 15, 4, false, 30, TrialEnd::kStepLimit));
  for (int h = 0; h < 3; ++h) after.push_back(Trial("random", 15, h, true, 4));
  after.push_back(Trial("random", 15, 3, false, 30, TrialEnd::kStepLimit));
  after.push_back(Trial("random", 15, 4, true, 2));
  after.push_back(Trial("random", 15, 5, true, 9));
  const auto a = RunFolder("compare_a", before, 6), b = RunFolder("compare_b", after, 6);
  const ComparisonResult r = CompareStudies(Sides({a}, {b}));
  ASSERT_EQ(r.rows.size(), 1u);
  const ComparisonRow& row = r.rows[0];
  EXPECT_EQ(row.a.trials, 5);
  EXPECT_DOUBLE_EQ(row.a.success_rate, 0.8);
  EXPECT_DOUBLE_EQ(row.success.difference, 0.0);  // one heap lost, one gained
  EXPECT_DOUBLE_EQ(row.success.p_value, 1.0);
  EXPECT_EQ(row.both_solve, 3);
  EXPECT_DOUBLE_EQ(row.actions.difference, 0.0);
  EXPECT_TRUE(row.within_noise);
  EXPECT_EQ(row.identical, 3);
  EXPECT_EQ(r.shared_trials, 5);
  // the JSON and the table carry the same figures
  const nlohmann::json j = ComparisonToJson(r);
  EXPECT_EQ(j.at("rows").at(0).at("both_solve"), 3);
  EXPECT_NE(FormatComparison(r).find("5 trials on shared heaps, 3 identical"), std::string::npos);
  EXPECT_TRUE(r.differences.empty());
  // another configuration is named, not hidden
  nlohmann::json m = nlohmann::json::parse(ReadFile(b / "run.json"));
  m["heaps"] = 7;
  WriteFileAtomic(b / "run.json", m.dump());
  const ComparisonResult changed = CompareStudies(Sides({a}, {b}));
  ASSERT_EQ(changed.differences.size(), 0u);  // only the configuration and code count
  m["code_version"] = "other";
  WriteFileAtomic(b / "run.json", m.dump());
  const ComparisonResult coded = CompareStudies(Sides({a}, {b}));
  ASSERT_EQ(coded.differences.size(), 1u);
  EXPECT_EQ(coded.differences[0], "code_version: null against \"other\"");
  // a baseline: every policy of b against random of a
  std::vector<TrialRecord> other = after;
  for (TrialRecord& t : other) t.policy = "largest-first";
  const auto c = RunFolder("compare_c", other, 6);
  const ComparisonResult vs = CompareStudies(Sides({a}, {c}, "random"));
  ASSERT_EQ(vs.rows.size(), 1u);
  EXPECT_EQ(vs.rows[0].b.policy, "largest-first");
  EXPECT_EQ(vs.rows[0].identical, 0);  // another policy is never "identical"
}

TEST(CompareStudies, ATrialTwiceOnOneSideOrAnotherHeapSeedIsRefused) {
  const auto a = RunFolder("compare_twice_a", {Trial("random", 15, 0, true, 3)}, 1);
  EXPECT_THROW(CompareStudies(Sides({a, a}, {a})), std::invalid_argument);
  TrialRecord moved = Trial("random", 15, 0, true, 3);
  moved.heap_seed = 99;
  const auto b = RunFolder("compare_twice_b", {moved}, 1);
  try {
    CompareStudies(Sides({a}, {b}));
    ADD_FAILURE() << "another heap seed was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("another seed"), std::string::npos) << e.what();
  }
  const auto empty = RunFolder("compare_none", {Trial("random", 10, 0, true, 3)}, 1);
  EXPECT_THROW(CompareStudies(Sides({a}, {empty})), std::invalid_argument);
}

// the committed 1000-heap physical study at N = 15, unpacked into a run folder
std::filesystem::path CommittedRun() {
  const std::filesystem::path src = MECHSEARCH_SOURCE_DIR "/docs/study/physical1000_n15";
  const auto dir = testing::TempDir("report_committed");
  std::filesystem::copy_file(src / "run.json", dir / "run.json",
                             std::filesystem::copy_options::overwrite_existing);
  const std::string unpack = "zstd -dcq '" + (src / "trials.jsonl.zst").string() + "' > '" +
                             (dir / "trials.jsonl").string() + "'";
  EXPECT_EQ(std::system(unpack.c_str()), 0) << unpack;
  return dir;
}

const Finding& FindingAbout(const StudyReport& r, const std::string& words) {
  for (const Finding& f : r.findings) {
    if (f.claim.find(words) != std::string::npos) return f;
  }
  ADD_FAILURE() << "no finding about " << words;
  static const Finding none;
  return none;
}

TEST(StudyReport, AFindingThatFourHeapsCannotTellTheCommittedThousandDecide) {
  const auto dir = CommittedRun();
  std::set<std::pair<int, int>> four;
  for (int h = 0; h < 4; ++h) four.insert({15, h});
  const StudyReport few = SummarizeStudy(dir, &four), all = SummarizeStudy(dir);
  ASSERT_EQ(few.Find("largest-first", 15)->trials, 4);
  ASSERT_EQ(all.Find("largest-first", 15)->trials, 1000);
  // the order of mean actions: cannot be told at 4 heaps, holds at 1000
  const Finding& order = FindingAbout(few, "ordered");
  EXPECT_EQ(order.verdict, Verdict::kCannotTell) << order.evidence;
  EXPECT_EQ(FindingAbout(all, "ordered").verdict, Verdict::kHolds);
  // Largest-First's success against 85-97%: 4 heaps cannot place it, 1000 put it at 70%
  const Verdict lf4 = VerdictWithin(few.Find("largest-first", 15)->success_ci, 0.85, 0.97);
  EXPECT_EQ(lf4, Verdict::kCannotTell);
  const Finding& range = FindingAbout(few, "85%");
  EXPECT_EQ(range.verdict, Verdict::kCannotTell) << range.evidence;
  EXPECT_GT(range.heaps_to_decide, 4) << range.evidence;
  EXPECT_EQ(FindingAbout(all, "85%").verdict, Verdict::kDoesNotHold);
  EXPECT_NE(FindingAbout(few, "85%")
                .evidence.find("Largest-First N=15: 75.0% [19.4, 99.4] (cannot "
                               "tell)"),
            std::string::npos);
  // the intervals of 1000 trials are narrow and hold the rate
  const PolicyStats& lf = *all.Find("largest-first", 15);
  EXPECT_TRUE(lf.success_ci.Contains(lf.success_rate));
  EXPECT_LT(lf.success_ci.high - lf.success_ci.low, 0.06);
  EXPECT_TRUE(lf.actions_ci.Contains(lf.mean_actions));
}

}  // namespace
}  // namespace mechsearch
