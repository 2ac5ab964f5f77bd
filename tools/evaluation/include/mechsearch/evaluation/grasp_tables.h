// The grasp tables of an object set, computed (or read from the set's cache) in parallel, and
// what they hold: grasps per object, and the share of objects with a grasp above the seed's
// thresholds, over the whole set and per shape family (`mechsearch objects grasps`).
#pragma once

#include <functional>
#include <map>
#include <string>

#include <nlohmann/json_fwd.hpp>

#include "mechsearch/models/grasp_table.h"
#include "mechsearch/models/object_set.h"

namespace mechsearch {

struct GraspTablesConfig {
  GraspTableOptions options;               // the tables (their cache key)
  int workers = 1;                         // results do not depend on it
  std::function<void(int, int)> progress;  // (done, total), from the calling thread
};

// the share of objects whose best grasp of each kind reaches the seed's thresholds, t_thresh
// 0.15 and t_high 0.3 (a census of the set: no interval). Copyable, movable.
struct GraspShares {
  int objects = 0;
  double jaw_015 = 0, jaw_03 = 0, suction_015 = 0, suction_03 = 0;
};

struct GraspTablesResult {
  int objects = 0;
  double median_jaw_grasps = 0, median_suction_grasps = 0;  // per object
  GraspShares all;
  std::map<std::string, GraspShares> by_family;
  double wall_s = 0, median_s_per_object = 0;
};

// every object's table, on config.workers threads; throws what a table's load or
// computation throws (naming the object's file)
GraspTablesResult RunGraspTables(const ObjectSet& set, const GraspTablesConfig& config);

// the figures as JSON (the keys `objects grasps --json` has written since its first version,
// and by_family), and as the lines the command prints
nlohmann::json GraspTablesJson(const GraspTablesResult& result);
std::string GraspTablesText(const GraspTablesResult& result);

}  // namespace mechsearch
