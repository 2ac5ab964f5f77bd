// Import of real meshes (OBJ, STL, PLY, OFF, glTF/GLB) into simulation-ready objects.
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <string_view>

#include "mechsearch/models/object_model.h"

namespace mechsearch {

enum class LengthUnit { kMillimetre, kCentimetre, kMetre };

// options for ImportMesh; the cache key covers the file content and every field here.
struct ImportOptions {
  LengthUnit units = LengthUnit::kMetre;
  double scale = 1.0;               // applied after the unit conversion
  double fit_longest = 0.0;         // m; > 0: then scaled so that its longest side is this
  std::string name_suffix;          // appended to the name taken from the file's stem
  double density = 500.0;           // kg/m^3
  int max_hulls = 16;               // convex parts per object at most
  int max_hull_vertices = 32;       // vertices per convex part at most
  double min_longest_side = 0.005;  // m; smaller is rejected as absurd
  double max_longest_side = 1.0;    // m; larger is rejected as absurd
  std::filesystem::path cache_dir;  // empty: no cache
  // called as each stage starts ("reading the mesh", "repairing the mesh", "decomposing it
  // into convex parts"), so a caller watching from outside knows where a crash happened; not
  // part of the cache key
  std::function<void(std::string_view stage)> on_stage;
};

// what happened to one file.
struct ImportReport {
  std::string file;
  bool ok = false;
  bool cached = false;
  bool repaired = false;  // the mesh went through alpha wrapping
  std::string error;      // one line: the reason, when !ok
  int hull_count = 0;
  double hull_volume_ratio = 0.0;  // summed hull volume / repaired mesh volume
  double mass = 0.0;
  double seconds = 0.0;
};

// imports one mesh file: all triangles of the scene in metres (units, then scale), checked
// (missing/empty/unreadable file, no triangles, NaN/inf, all faces degenerate, flat, size
// outside [min_longest_side, max_longest_side]); a mesh that is not a closed solid is
// repaired (holes filled, else alpha-wrapped; report.repaired); the render mesh is
// simplified to about 2000 triangles, then decomposed into convex hulls; mass from the hulls
// at options.density, centred at the centre of mass. With cache_dir, the result is stored
// under cache_dir/KEY (KEY = hash of the file bytes and the options; cache_dir is not part
// of it) and a later import of the same bytes and options loads it (report.cached).
// On failure returns std::nullopt-like: report.ok = false with report.error set to one
// line naming the reason (not the file), and the returned model is empty. Never throws.
ObjectModel ImportMesh(const std::filesystem::path& file, const ImportOptions& options,
                       ImportReport& report);

}  // namespace mechsearch
