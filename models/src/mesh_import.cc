#include "mechsearch/models/mesh_import.h"

#include <algorithm>
#include <array>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <exception>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <assimp/Importer.hpp>
#include <nlohmann/json.hpp>

#include "mechsearch/base/io.h"
#include "mechsearch/base/json_read.h"
#include "mechsearch/models/decompose.h"
#include "mechsearch/models/mesh.h"
#include "mechsearch/models/object_set.h"

namespace mechsearch {
namespace {

// alpha wrapping of open meshes, as fractions of the bounding-box diagonal
constexpr double kWrapAlpha = 1.0 / 50.0;
constexpr double kWrapOffset = 1.0 / 600.0;
// render meshes above this many triangles are simplified to it
constexpr int kVisualFaces = 2000;
// bumped whenever the pipeline changes what it produces, so old cache entries miss
constexpr const char* kPipelineVersion = "mechsearch-import-2";
// a triangle with less area than this fraction of the squared diagonal counts as degenerate
constexpr double kDegenerateArea = 1e-12;
// the stages reported through ImportOptions::on_stage
constexpr std::string_view kStageRead = "reading the mesh";
constexpr std::string_view kStageRepair = "repairing the mesh";
constexpr std::string_view kStageDecompose = "decomposing it into convex parts";
// a mesh thinner than this fraction of its longest extent is flat
constexpr double kFlatThickness = 1e-6;

double MetresPerUnit(LengthUnit unit) {
  switch (unit) {
    case LengthUnit::kMillimetre:
      return 1e-3;
    case LengthUnit::kCentimetre:
      return 1e-2;
    case LengthUnit::kMetre:
      return 1.0;
  }
  return 1.0;
}

// one line: newlines and tabs become spaces, trailing blanks and periods trimmed
std::string OneLine(std::string text) {
  for (char& c : text) {
    if (c == '\n' || c == '\r' || c == '\t') c = ' ';
  }
  while (!text.empty() && (text.back() == ' ' || text.back() == '.')) text.pop_back();
  return text;
}

std::string Number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.4g", v);
  return buf;
}

// file stem (and the caller's suffix) reduced to [A-Za-z0-9_-]
std::string SanitizedName(const std::filesystem::path& file, const std::string& suffix) {
  std::string name = file.stem().string() + suffix;
  for (char& c : name) {
    bool ok = (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') ||
              c == '_' || c == '-';
    if (!ok) c = '_';
  }
  return name.empty() ? std::string("mesh") : name;
}

// every option that changes the result, in a stable text form
std::string OptionsKey(const ImportOptions& o) {
  char buf[320];
  std::snprintf(buf, sizeof(buf),
                "%s units=%d scale=%.17g density=%.17g hulls=%d verts=%d min=%.17g max=%.17g",
                kPipelineVersion, static_cast<int>(o.units), o.scale, o.density, o.max_hulls,
                o.max_hull_vertices, o.min_longest_side, o.max_longest_side);
  std::string key = buf;
  // a fitted size is a new key (and colour); unfitted imports keep their old keys
  if (o.fit_longest > 0.0) {
    std::snprintf(buf, sizeof(buf), " fit=%.17g", o.fit_longest);
    key += buf;
  }
  return key;
}

// a saturated, not too dark colour picked by the content hash (hsv to rgb)
Eigen::Vector4f ColourFromHash(const std::string& hex) {
  uint64_t h = std::strtoull(hex.c_str(), nullptr, 16);
  double hue = static_cast<double>(h % 3600) / 3600.0 * 6.0;
  double sat = 0.55 + 0.25 * static_cast<double>((h >> 16) % 256) / 255.0;
  double val = 0.75 + 0.2 * static_cast<double>((h >> 24) % 256) / 255.0;
  int sector = static_cast<int>(hue) % 6;
  double f = hue - std::floor(hue);
  double p = val * (1.0 - sat), q = val * (1.0 - sat * f), t = val * (1.0 - sat * (1.0 - f));
  const double rgb[6][3] = {{val, t, p}, {q, val, p}, {p, val, t},
                            {p, q, val}, {t, p, val}, {val, p, q}};
  return Eigen::Vector4f(static_cast<float>(rgb[sector][0]), static_cast<float>(rgb[sector][1]),
                         static_cast<float>(rgb[sector][2]), 1.0f);
}

// reads every triangle of every mesh in the scene (node transforms applied), welding
// vertices by exact position; false with a reason when assimp cannot read the file.
bool ReadTriangles(const std::filesystem::path& file, TriMesh& mesh, std::string& error) {
  Assimp::Importer importer;
  // drop points and lines; keep degenerate triangles so they can be reported as such
  importer.SetPropertyInteger(AI_CONFIG_PP_SBP_REMOVE,
                              aiPrimitiveType_POINT | aiPrimitiveType_LINE);
  const unsigned flags = aiProcess_Triangulate | aiProcess_JoinIdenticalVertices |
                         aiProcess_PreTransformVertices | aiProcess_SortByPType |
                         aiProcess_ValidateDataStructure;
  const aiScene* scene = importer.ReadFile(file.string(), flags);
  if (!scene) {
    std::string why = importer.GetErrorString();
    // the caller names the file already: keep only its name in assimp's message
    const std::string full = file.string(), base = file.filename().string();
    for (size_t at = why.find(full); !full.empty() && at != std::string::npos;
         at = why.find(full, at)) {
      why.replace(at, full.size(), base);
      at += base.size();
    }
    error = "unreadable mesh: " + (why.empty() ? std::string("unknown format") : why);
    return false;
  }
  // normals or uvs keep assimp from joining vertices; weld by position for a solid
  std::unordered_map<std::string, int> index;
  auto vertex = [&](const aiVector3D& p) {
    std::string key(reinterpret_cast<const char*>(&p), sizeof(p));
    auto [it, inserted] = index.emplace(std::move(key), static_cast<int>(mesh.vertices.size()));
    if (inserted) mesh.vertices.emplace_back(p.x, p.y, p.z);
    return it->second;
  };
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    const aiMesh* am = scene->mMeshes[m];
    if (!am || !am->mVertices) continue;
    for (unsigned f = 0; f < am->mNumFaces; ++f) {
      const aiFace& face = am->mFaces[f];
      if (face.mNumIndices != 3) continue;
      Eigen::Vector3i tri;
      bool ok = true;
      for (int k = 0; k < 3; ++k) {
        unsigned i = face.mIndices[k];
        if (i >= am->mNumVertices) {
          ok = false;
          break;
        }
        tri[k] = vertex(am->mVertices[i]);
      }
      if (ok) mesh.faces.push_back(tri);
    }
  }
  return true;
}

// extent of the points along their thinnest principal direction
double Thickness(const std::vector<Eigen::Vector3d>& points) {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& p : points) mean += p;
  mean /= static_cast<double>(points.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const Eigen::Vector3d& p : points) cov += (p - mean) * (p - mean).transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  Eigen::Vector3d axis = eig.eigenvectors().col(0);  // smallest eigenvalue first
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const Eigen::Vector3d& p : points) {
    double t = axis.dot(p - mean);
    lo = std::min(lo, t);
    hi = std::max(hi, t);
  }
  return hi - lo;
}

// cache entry of one (content, options) key: a one-object set folder plus a note
struct CacheEntry {
  std::filesystem::path dir;
  std::filesystem::path object_file;
  std::filesystem::path note_file;
};

CacheEntry CacheEntryFor(const ImportOptions& options, const std::string& key,
                         const std::string& name) {
  CacheEntry e;
  e.dir = options.cache_dir / key;
  e.object_file = e.dir / "objects" / (name + ".msgpack");
  e.note_file = e.dir / "import.json";
  return e;
}

void FillReport(const ObjectModel& object, ImportReport& report) {
  report.ok = true;
  report.error.clear();
  report.hull_count = static_cast<int>(object.hulls.size());
  report.hull_volume_ratio =
      object.mesh_volume > 0.0 ? object.hull_volume / object.mesh_volume : 0.0;
  report.mass = object.mass;
}

// ---------------------------------------------------------------- steps of an import

// options that cannot give a sane object; empty when they can
std::string CheckOptions(const ImportOptions& options) {
  if (!(options.scale > 0.0) || !std::isfinite(options.scale)) return "invalid scale (must be > 0)";
  if (!(options.fit_longest >= 0.0) || !std::isfinite(options.fit_longest)) {
    return "invalid fitted size (must be >= 0 m)";
  }
  if (!(options.density > 0.0) || !std::isfinite(options.density)) {
    return "invalid density (must be > 0)";
  }
  if (options.max_hulls < 1) return "invalid max_hulls (must be >= 1)";
  if (options.max_hull_vertices < 4) return "invalid max_hull_vertices (must be >= 4)";
  if (!(options.min_longest_side < options.max_longest_side)) {
    return "invalid size bounds (min_longest_side must be below max_longest_side)";
  }
  return "";
}

// the bytes of the file itself; why they cannot be read, empty when they can
std::string ReadMeshBytes(const std::filesystem::path& file, std::string& bytes) {
  std::error_code ec;
  std::filesystem::file_status status = std::filesystem::status(file, ec);
  if (ec || !std::filesystem::exists(status)) return "file not found";
  if (std::filesystem::is_directory(status)) return "not a file (a directory)";
  try {
    bytes = ReadFile(file);
  } catch (const std::exception& e) {
    // ReadFile names the file, which the caller names already
    std::string why = e.what();
    const std::string prefix = file.string() + ": ";
    if (why.starts_with(prefix)) why = why.substr(prefix.size());
    return "unreadable file: " + why;
  }
  if (bytes.empty()) return "empty file (0 bytes)";
  return "";
}

// the object of a cache entry, renamed for this file; none when the entry is missing or
// corrupt (it is rebuilt)
std::optional<ObjectModel> LoadCached(const CacheEntry& cache, const std::filesystem::path& file,
                                      const std::string& name, ImportReport& report) {
  std::error_code ec;
  if (!std::filesystem::exists(cache.object_file, ec)) return std::nullopt;
  try {
    ObjectModel object = LoadObjectFile(cache.object_file);
    object.name = name;
    object.source = file.string();
    try {
      report.repaired = ParseJson(ReadFile(cache.note_file)).value("repaired", false);
    } catch (const std::exception&) {
      report.repaired = false;
    }
    report.cached = true;
    FillReport(object, report);
    return object;
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

// the file's triangles scaled to metres; why they are unusable, empty when they are not
std::string ReadTrianglesInMetres(const std::filesystem::path& file, const ImportOptions& options,
                                  TriMesh& mesh) {
  std::string error;
  if (!ReadTriangles(file, mesh, error)) return error;
  if (mesh.faces.empty()) return "no triangles in the file";
  if (!AllFinite(mesh)) return "non-finite vertex coordinates (NaN or inf)";
  const double factor = MetresPerUnit(options.units) * options.scale;
  for (Eigen::Vector3d& v : mesh.vertices) v *= factor;
  if (!AllFinite(mesh)) return "non-finite vertex coordinates after scaling (overflow)";
  // fitted: the longest side of its box becomes the asked size
  if (options.fit_longest > 0.0) {
    const double longest = BoundsOf(mesh.vertices).Size().maxCoeff();
    if (!(longest > 0.0)) return "degenerate: all vertices at one point (nothing to fit)";
    for (Eigen::Vector3d& v : mesh.vertices) v *= options.fit_longest / longest;
  }
  return "";
}

// the mesh without zero-area triangles (and the vertices only they used)
TriMesh WithoutDegenerateTriangles(const TriMesh& mesh) {
  const double diag = BoundsOf(mesh.vertices).Size().norm();
  TriMesh kept;
  std::vector<int> remap(mesh.vertices.size(), -1);
  for (const Eigen::Vector3i& f : mesh.faces) {
    const Eigen::Vector3d& a = mesh.vertices[f[0]];
    double area2 = (mesh.vertices[f[1]] - a).cross(mesh.vertices[f[2]] - a).norm();
    if (!(area2 > 2.0 * kDegenerateArea * diag * diag)) continue;
    Eigen::Vector3i g;
    for (int k = 0; k < 3; ++k) {
      if (remap[f[k]] < 0) {
        remap[f[k]] = static_cast<int>(kept.vertices.size());
        kept.vertices.push_back(mesh.vertices[f[k]]);
      }
      g[k] = remap[f[k]];
    }
    kept.faces.push_back(g);
  }
  return kept;
}

// why the mesh is no plausible size for an object to pick, empty when it is
std::string CheckPlausibleSize(const TriMesh& mesh, const ImportOptions& options) {
  const double longest = BoundsOf(mesh.vertices).Size().maxCoeff();
  if (longest < options.min_longest_side || longest > options.max_longest_side) {
    return "absurd size: longest side " + Number(longest) + " m is outside [" +
           Number(options.min_longest_side) + ", " + Number(options.max_longest_side) +
           "] m (check units and scale)";
  }
  if (Thickness(mesh.vertices) < kFlatThickness * longest) {
    return "degenerate: flat mesh (all triangles in one plane, no volume)";
  }
  return "";
}

// a closed solid as is, else holes filled, else alpha-wrapped (report.repaired); empty
// when the repair failed
TriMesh MakeSolid(TriMesh& mesh, ImportReport& report) {
  if (IsClosedSolid(mesh)) return std::move(mesh);
  report.repaired = true;
  TriMesh solid = FillHoles(mesh);
  if (solid.empty()) solid = AlphaWrap(mesh, kWrapAlpha, kWrapOffset);
  return solid;
}

// render mesh (simplified when large), then the convex parts of it
ObjectModel DecomposedObject(TriMesh solid, const ImportOptions& options) {
  ObjectModel object;
  object.visual = static_cast<int>(solid.faces.size()) > kVisualFaces
                      ? Simplify(solid, kVisualFaces)
                      : std::move(solid);
  DecomposeOptions decompose;
  decompose.max_hulls = options.max_hulls;
  decompose.max_hull_vertices = options.max_hull_vertices;
  object.hulls = DecomposeConvex(object.visual, decompose);
  return object;
}

// stores the object for next time; a failed write only costs the next import its time
void StoreInCache(const CacheEntry& cache, const ObjectModel& object, bool repaired) {
  try {
    std::filesystem::create_directories(cache.dir);
    WriteFileAtomic(cache.note_file, nlohmann::json({{"repaired", repaired}}).dump() + "\n");
    SaveObject(cache.dir, object);
  } catch (const std::exception&) {
  }
}

// the file's triangles in metres without the degenerate ones, of a plausible size: "" or why not
std::string ReadCleanTriangles(const std::filesystem::path& file, const ImportOptions& options,
                               TriMesh& mesh) {
  std::string why = ReadTrianglesInMetres(file, options, mesh);
  if (!why.empty()) return why;
  const size_t total_faces = mesh.faces.size();
  TriMesh kept = WithoutDegenerateTriangles(mesh);
  if (kept.faces.empty())
    return "degenerate: all " + std::to_string(total_faces) + " triangles have zero area";
  mesh = std::move(kept);
  return CheckPlausibleSize(mesh, options);
}

}  // namespace

ObjectModel ImportMesh(const std::filesystem::path& file, const ImportOptions& options,
                       ImportReport& report) {
  const auto start = std::chrono::steady_clock::now();
  report = ImportReport{};
  report.file = file.string();
  auto elapsed = [&]() {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  };
  auto fail = [&](const std::string& reason) {
    report.ok = false;
    report.error = OneLine(reason);
    report.seconds = elapsed();
    return ObjectModel{};
  };

  try {
    std::string why = CheckOptions(options);
    if (!why.empty()) return fail(why);
    std::string bytes;
    why = ReadMeshBytes(file, bytes);
    if (!why.empty()) return fail(why);

    // cache lookup: content plus every option
    const std::string name = SanitizedName(file, options.name_suffix);
    const std::string key = ContentHash(bytes + '\n' + OptionsKey(options));
    CacheEntry cache;
    if (!options.cache_dir.empty()) {
      cache = CacheEntryFor(options, key, name);
      std::optional<ObjectModel> cached = LoadCached(cache, file, name, report);
      if (cached) {
        report.seconds = elapsed();
        return std::move(*cached);
      }
    }

    // triangles in metres, without degenerate ones
    auto stage = [&](std::string_view what) {
      if (options.on_stage) options.on_stage(what);
    };
    stage(kStageRead);
    TriMesh mesh;
    why = ReadCleanTriangles(file, options, mesh);
    if (!why.empty()) return fail(why);

    // a closed solid, and the object made of it
    stage(kStageRepair);
    TriMesh solid = MakeSolid(mesh, report);
    if (solid.empty()) return fail("repair failed: alpha wrapping gave no closed surface");
    const double mesh_volume = ComputeMassProperties(solid).volume;
    if (!(mesh_volume > 0.0)) return fail("degenerate: the solid has zero volume");
    stage(kStageDecompose);
    ObjectModel object = DecomposedObject(std::move(solid), options);
    if (object.hulls.empty()) return fail("convex decomposition failed (no hull)");
    object.name = name;
    object.family = "imported";
    object.source = file.string();
    object.mesh_volume = mesh_volume;
    object.rgba = ColourFromHash(key);
    SetMassFromHulls(object, options.density);
    if (!(object.mass > 0.0) || !std::isfinite(object.mass)) {
      return fail("degenerate: convex parts have zero volume");
    }

    if (!options.cache_dir.empty()) StoreInCache(cache, object, report.repaired);
    FillReport(object, report);
    report.seconds = elapsed();
    return object;
  } catch (const std::exception& e) {
    return fail(std::string("internal error: ") + e.what());
  } catch (...) {
    return fail("internal error");
  }
}

}  // namespace mechsearch
