#include "mechsearch/evaluation/grasp_tables.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <vector>

#include <nlohmann/json.hpp>

#include "mechsearch/base/statistics.h"
#include "mechsearch/base/worker_pool.h"

namespace mechsearch {
namespace {

using Clock = std::chrono::steady_clock;

// the seed's grasp thresholds: t_thresh (the target) and t_high (others, with pushing)
constexpr double kThresh = 0.15, kHigh = 0.3;

// the best grasp of each kind of one object
struct Best {
  double jaw = 0, suction = 0;
};

GraspShares SharesOf(const std::vector<Best>& best) {
  auto share = [&](double Best::*kind, double t) {
    if (best.empty()) return 0.0;
    const auto n =
        std::count_if(best.begin(), best.end(), [&](const Best& b) { return b.*kind >= t; });
    return static_cast<double>(n) / static_cast<double>(best.size());
  };
  return {static_cast<int>(best.size()), share(&Best::jaw, kThresh), share(&Best::jaw, kHigh),
          share(&Best::suction, kThresh), share(&Best::suction, kHigh)};
}

nlohmann::json SharesJson(const GraspShares& s) {
  return {{"objects", s.objects},
          {"jaw_share_at_0.15", s.jaw_015},
          {"jaw_share_at_0.3", s.jaw_03},
          {"suction_share_at_0.15", s.suction_015},
          {"suction_share_at_0.3", s.suction_03}};
}

}  // namespace

GraspTablesResult RunGraspTables(const ObjectSet& set, const GraspTablesConfig& config) {
  const size_t n = set.size();
  std::vector<double> seconds(n), jaw_count(n), suction_count(n);
  std::vector<Best> best(n);
  const auto start = Clock::now();
  // each object's table, in parallel; the cache makes a second run a read
  WorkerPoolOptions pool;
  pool.workers = config.workers;
  pool.progress = config.progress;
  ParallelFor(static_cast<int>(n), pool, [&](int item) {
    const size_t i = static_cast<size_t>(item);
    const auto t0 = Clock::now();
    const GraspTable t = LoadOrComputeGraspTable(set, i, config.options);
    seconds[i] = std::chrono::duration<double>(Clock::now() - t0).count();
    best[i] = {t.jaw.empty() ? 0.0 : t.jaw.front().quality,
               t.suction.empty() ? 0.0 : t.suction.front().quality};
    jaw_count[i] = static_cast<double>(t.jaw.size());
    suction_count[i] = static_cast<double>(t.suction.size());
  });
  GraspTablesResult r;
  r.wall_s = std::chrono::duration<double>(Clock::now() - start).count();
  r.objects = static_cast<int>(n);
  r.median_s_per_object = Quantile(seconds, 0.5);
  r.median_jaw_grasps = Quantile(jaw_count, 0.5);
  r.median_suction_grasps = Quantile(suction_count, 0.5);
  // the shares over the set and per family
  r.all = SharesOf(best);
  std::map<std::string, std::vector<Best>> by_family;
  for (size_t i = 0; i < n; ++i) by_family[set.summaries()[i].family].push_back(best[i]);
  for (const auto& [family, members] : by_family) r.by_family[family] = SharesOf(members);
  return r;
}

nlohmann::json GraspTablesJson(const GraspTablesResult& r) {
  nlohmann::json j = SharesJson(r.all);
  nlohmann::json families = nlohmann::json::object();
  for (const auto& [family, shares] : r.by_family) families[family] = SharesJson(shares);
  j["by_family"] = families;
  j["median_jaw_grasps"] = r.median_jaw_grasps;
  j["median_suction_grasps"] = r.median_suction_grasps;
  j["wall_s"] = r.wall_s;
  j["median_s_per_object"] = r.median_s_per_object;
  return j;
}

std::string GraspTablesText(const GraspTablesResult& r) {
  char buf[512];
  std::snprintf(buf, sizeof(buf),
                "%d grasp tables in %.1f s (median %.3f s per object): median %.0f jaw and %.0f "
                "suction grasps per object; objects with a jaw grasp of quality >= 0.15: %.0f%%, "
                ">= 0.3: %.0f%%; with a suction grasp >= 0.15: %.0f%%, >= 0.3: %.0f%%\n",
                r.objects, r.wall_s, r.median_s_per_object, r.median_jaw_grasps,
                r.median_suction_grasps, 100 * r.all.jaw_015, 100 * r.all.jaw_03,
                100 * r.all.suction_015, 100 * r.all.suction_03);
  std::string out = buf;
  std::snprintf(buf, sizeof(buf), "%-14s %7s %12s %16s\n", "family", "objects", "jaw >= 0.15",
                "suction >= 0.15");
  out += buf;
  for (const auto& [family, s] : r.by_family) {
    std::snprintf(buf, sizeof(buf), "%-14s %7d %11.0f%% %15.0f%%\n", family.c_str(), s.objects,
                  100 * s.jaw_015, 100 * s.suction_015);
    out += buf;
  }
  return out;
}

}  // namespace mechsearch
