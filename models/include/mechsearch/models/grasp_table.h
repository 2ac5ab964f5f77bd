// The grasps of one object, computed once on its mesh and cached beside its hulls: the
// seed's full-state planners index such a table (Dex-Net 1.0's grasp database) by the
// object's simulated pose. Antipodal parallel-jaw grasps and suction grasps on surface
// points, each with its robust quality (grasp_quality.h).
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "mechsearch/models/grasp_quality.h"
#include "mechsearch/models/object_model.h"
#include "mechsearch/models/object_set.h"

namespace mechsearch {

// what a table is computed with; every field is part of its cache key
struct GraspTableOptions {
  int jaw_pairs = 100;              // antipodal contact pairs sampled on the surface
  int approaches_per_pair = 4;      // approach directions around each pair's axis
  int suction_points = 100;         // surface points tried for the cup
  double antipodal_friction = 0.5;  // the cone a sampled axis must lie in at both contacts
  JawModel jaw;
  SuctionModel cup;
  QualitySampling jaw_sampling;
  QualitySampling suction_sampling = SuctionSampling();
  uint64_t seed = 0;  // with the object's name, the table's random stream
};

struct JawEntry {
  JawGrasp grasp;  // object frame
  double quality = 0.0;
};
struct SuctionEntry {
  SuctionGrasp grasp;  // object frame
  double quality = 0.0;
};

// copyable and movable
struct GraspTable {
  std::string key;  // the object's content and the options, hashed
  std::vector<JawEntry> jaw;
  std::vector<SuctionEntry> suction;
};

// samples and rates the grasps of an object: a pure function of the object and options.
// Jaw: a surface point, an axis drawn inside its friction cone, the opposite surface along
// it; kept when the axis lies in the friction cone there too and the width fits the opening,
// then rated for each approach. Suction: area-weighted surface points, the cup along the
// inward normal. Entries are sorted by quality, best first.
GraspTable ComputeGraspTable(const ObjectModel& object, const GraspTableOptions& options);

// the cache key of an object's table: its object file's bytes and every option
std::string GraspTableKey(const std::string& object_bytes, const GraspTableOptions& options);

// the table of object i of a set: read from DIR/grasps/NAME.msgpack when its key matches,
// else computed and written there atomically (a damaged or stale file is recomputed; a
// folder that cannot be written to only loses the cache). Safe
// from several threads at once; two threads on one object compute it twice and each write
// is whole.
GraspTable LoadOrComputeGraspTable(const ObjectSet& set, size_t index,
                                   const GraspTableOptions& options);

// the file form (MessagePack); throws naming what is wrong when it is not a table
std::string SerializeGraspTable(const GraspTable& table);
GraspTable ParseGraspTable(std::string_view bytes);

}  // namespace mechsearch
