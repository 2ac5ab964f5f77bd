#include "mechsearch/models/procedural.h"

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <mutex>
#include <numbers>
#include <stdexcept>

#include <unistd.h>

#include "mechsearch/base/random.h"
#include "mechsearch/base/worker_pool.h"
#include "mechsearch/models/object_set.h"

namespace mechsearch {
namespace {

using Part = std::vector<Eigen::Vector3d>;
using Profile = std::vector<Eigen::Vector2d>;  // (radius, height) pairs
constexpr double kPi = std::numbers::pi;

// a box part between two corners
Part BoxPart(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  Part p;
  for (int i = 0; i < 8; ++i) {
    p.emplace_back(i & 1 ? hi.x() : lo.x(), i & 2 ? hi.y() : lo.y(), i & 4 ? hi.z() : lo.z());
  }
  return p;
}

// revolves a (radius, z) profile about the z axis over [a0, a1] with `steps` intervals
Part Revolve(const Profile& profile, double a0, double a1, int steps) {
  Part p;
  for (int i = 0; i <= steps; ++i) {
    double a = a0 + (a1 - a0) * i / steps;
    for (const Eigen::Vector2d& rz : profile) {
      p.emplace_back(rz.x() * std::cos(a), rz.x() * std::sin(a), rz.y());
    }
  }
  return p;
}

// a full solid of revolution, the open end of the range excluded
Part RevolveFull(const Profile& profile, int steps) {
  Part p = Revolve(profile, 0.0, 2.0 * kPi * (steps - 1) / steps, steps - 1);
  return p;
}

// a convex solid of revolution split into angular sectors: ring and cup walls
std::vector<Part> Sectors(const Profile& profile, int sectors, int steps_per_sector) {
  std::vector<Part> parts;
  for (int s = 0; s < sectors; ++s) {
    double a0 = 2.0 * kPi * s / sectors;
    double a1 = 2.0 * kPi * (s + 1) / sectors;
    parts.push_back(Revolve(profile, a0, a1, steps_per_sector));
  }
  return parts;
}

// a circle of radius r about (cx, cz) in the profile plane
Profile CircleProfile(double cx, double cz, double r, int n) {
  Profile out;
  for (int i = 0; i < n; ++i) {
    double t = 2.0 * kPi * i / n;
    out.emplace_back(cx + r * std::cos(t), cz + r * std::sin(t));
  }
  return out;
}

// a sampled superellipsoid (convex for exponents <= 2); e = 1 is an ellipsoid
Part Superellipsoid(const Eigen::Vector3d& semi, double e1, double e2, int stacks, int slices) {
  auto spow = [](double v, double e) { return std::copysign(std::pow(std::abs(v), e), v); };
  Part p;
  p.emplace_back(0, 0, semi.z());
  p.emplace_back(0, 0, -semi.z());
  for (int i = 1; i < stacks; ++i) {
    double v = -kPi / 2 + kPi * i / stacks;
    for (int j = 0; j < slices; ++j) {
      double u = -kPi + 2.0 * kPi * j / slices;
      p.emplace_back(semi.x() * spow(std::cos(v), e1) * spow(std::cos(u), e2),
                     semi.y() * spow(std::cos(v), e1) * spow(std::sin(u), e2),
                     semi.z() * spow(std::sin(v), e1));
    }
  }
  return p;
}

// shape families: each returns its convex parts in a local frame
std::vector<Part> MakeBox(Rng& rng) {
  double longest = rng.Uniform(0.04, 0.18);
  Eigen::Vector3d size(longest, longest * rng.Uniform(0.3, 1.0), longest * rng.Uniform(0.15, 0.8));
  return {BoxPart(-size / 2, size / 2)};
}

std::vector<Part> MakeCylinder(Rng& rng) {
  double r = rng.Uniform(0.015, 0.05);
  double h = rng.Uniform(0.03, 0.18);
  return {RevolveFull({{r, -h / 2}, {r, h / 2}}, 20)};
}

std::vector<Part> MakeCapsule(Rng& rng) {
  double r = rng.Uniform(0.01, 0.035);
  double half = rng.Uniform(0.01, 0.07);
  Profile profile;
  for (int i = 0; i <= 4; ++i) {
    double t = kPi / 2 * i / 4;
    profile.emplace_back(r * std::cos(t), half + r * std::sin(t));
    profile.emplace_back(r * std::cos(t), -half - r * std::sin(t));
  }
  return {RevolveFull(profile, 16)};
}

std::vector<Part> MakeEllipsoid(Rng& rng) {
  Eigen::Vector3d semi(rng.Uniform(0.02, 0.08), rng.Uniform(0.015, 0.06), rng.Uniform(0.015, 0.05));
  return {Superellipsoid(semi, 1.0, 1.0, 8, 14)};
}

std::vector<Part> MakePolytope(Rng& rng) {
  Eigen::Vector3d semi(rng.Uniform(0.02, 0.08), rng.Uniform(0.02, 0.06), rng.Uniform(0.015, 0.05));
  int n = 8 + static_cast<int>(rng.Index(16));
  Part p;
  for (int i = 0; i < n; ++i) {
    Eigen::Vector3d d(rng.Normal(), rng.Normal(), rng.Normal());
    p.push_back(semi.cwiseProduct(d.normalized()));
  }
  return {p};
}

std::vector<Part> MakeSuperquadric(Rng& rng) {
  Eigen::Vector3d semi(rng.Uniform(0.02, 0.08), rng.Uniform(0.02, 0.06), rng.Uniform(0.015, 0.05));
  return {Superellipsoid(semi, rng.Uniform(0.3, 1.0), rng.Uniform(0.3, 1.0), 8, 14)};
}

std::vector<Part> MakeLShape(Rng& rng) {
  double l1 = rng.Uniform(0.06, 0.18), l2 = rng.Uniform(0.04, 0.14);
  double t = rng.Uniform(0.012, 0.03), w = rng.Uniform(0.02, 0.06);
  return {BoxPart({0, 0, 0}, {l1, t, w}), BoxPart({0, t, 0}, {t, l2, w})};
}

std::vector<Part> MakeTShape(Rng& rng) {
  double l1 = rng.Uniform(0.06, 0.18), l2 = rng.Uniform(0.05, 0.15);
  double t = rng.Uniform(0.012, 0.03), w = rng.Uniform(0.02, 0.06);
  return {BoxPart({-l1 / 2, l2 - t, 0}, {l1 / 2, l2, w}),
          BoxPart({-t / 2, 0, 0}, {t / 2, l2 - t, w})};
}

std::vector<Part> MakeCross(Rng& rng) {
  double l = rng.Uniform(0.06, 0.18);
  double t = rng.Uniform(0.012, 0.03), w = rng.Uniform(0.015, 0.05);
  return {BoxPart({-l / 2, -t / 2, 0}, {l / 2, t / 2, w}),
          BoxPart({-t / 2, t / 2, 0}, {t / 2, l / 2, w}),
          BoxPart({-t / 2, -l / 2, 0}, {t / 2, -t / 2, w})};
}

std::vector<Part> MakeRing(Rng& rng) {
  double big = rng.Uniform(0.025, 0.07);
  double small = rng.Uniform(0.006, std::min(0.018, 0.45 * big));
  return Sectors(CircleProfile(big, 0.0, small, 8), 10, 1);
}

// a cup-like vessel: a bottom disc plus wall sectors; top radius may flare (bowl)
std::vector<Part> Vessel(double r_bottom, double r_top, double height, double wall, int sectors) {
  double base = wall;
  std::vector<Part> parts = {RevolveFull({{r_bottom, 0.0}, {r_bottom, base}}, 16)};
  double r_base = r_bottom + (r_top - r_bottom) * base / height;
  Profile wall_profile = {
      {r_base - wall, base}, {r_base, base}, {r_top, height}, {r_top - wall, height}};
  for (Part& p : Sectors(wall_profile, sectors, 2)) parts.push_back(std::move(p));
  return parts;
}

std::vector<Part> MakeCup(Rng& rng) {
  double r = rng.Uniform(0.025, 0.05);
  return Vessel(r, r * rng.Uniform(1.0, 1.15), rng.Uniform(0.06, 0.14), rng.Uniform(0.003, 0.006),
                10);
}

std::vector<Part> MakeBowl(Rng& rng) {
  double top = rng.Uniform(0.05, 0.095);
  return Vessel(top * rng.Uniform(0.45, 0.65), top, rng.Uniform(0.04, 0.08),
                rng.Uniform(0.003, 0.006), 10);
}

std::vector<Part> MakeMug(Rng& rng) {
  double r = rng.Uniform(0.03, 0.045);
  double h = rng.Uniform(0.07, 0.11);
  std::vector<Part> parts = Vessel(r, r, h, rng.Uniform(0.003, 0.005), 10);
  // handle: a half torus in the xz plane outside the wall
  double hr = rng.Uniform(0.25, 0.35) * h;
  double hs = rng.Uniform(0.004, 0.007);
  Eigen::Vector3d centre(r - 0.002, 0.0, h / 2);
  const int segments = 4;
  for (int s = 0; s < segments; ++s) {
    Part p;
    for (int k = 0; k <= 1; ++k) {
      double phi = -kPi / 2 + kPi * (s + k) / segments;
      Eigen::Vector3d radial(std::cos(phi), 0.0, std::sin(phi));
      for (int i = 0; i < 6; ++i) {
        double t = 2.0 * kPi * i / 6;
        Eigen::Vector3d offset =
            hs * (std::cos(t) * radial + std::sin(t) * Eigen::Vector3d::UnitY());
        p.push_back(centre + hr * radial + offset);
      }
    }
    parts.push_back(std::move(p));
  }
  return parts;
}

// ---------------------------------------------------------------- household families

// flat packages and books: a slab
std::vector<Part> MakeBook(Rng& rng) {
  double length = rng.Uniform(0.10, 0.19);
  Eigen::Vector3d size(length, length * rng.Uniform(0.55, 0.85), rng.Uniform(0.012, 0.04));
  return {BoxPart(-size / 2, size / 2)};
}

// blister packs and carded goods: a thin card with one to four bumps on one face
std::vector<Part> MakeBlister(Rng& rng) {
  const double length = rng.Uniform(0.08, 0.16), width = length * rng.Uniform(0.55, 0.8);
  const double card = rng.Uniform(0.004, 0.007);
  std::vector<Part> parts = {BoxPart({-length / 2, -width / 2, 0}, {length / 2, width / 2, card})};
  const int bumps = 1 + static_cast<int>(rng.Index(4));
  const double cell = length / bumps;
  for (int b = 0; b < bumps; ++b) {
    const double bx = rng.Uniform(0.5, 0.8) * cell / 2, by = rng.Uniform(0.25, 0.4) * width;
    const double cx = -length / 2 + cell * (b + 0.5), h = rng.Uniform(0.008, 0.02);
    parts.push_back(BoxPart({cx - bx, -by, card}, {cx + bx, by, card + h}));
  }
  return parts;
}

// plates and saucers: a shallow vessel, wide and low
std::vector<Part> MakePlate(Rng& rng) {
  const double top = rng.Uniform(0.06, 0.095);
  return Vessel(top * rng.Uniform(0.55, 0.7), top, rng.Uniform(0.015, 0.025),
                rng.Uniform(0.004, 0.006), 10);
}

// bottles: a revolved body and shoulder, and a neck
std::vector<Part> MakeBottle(Rng& rng) {
  const double r = rng.Uniform(0.022, 0.04), h = rng.Uniform(0.10, 0.19);
  const double neck_r = r * rng.Uniform(0.35, 0.5), neck_h = h * rng.Uniform(0.1, 0.16);
  const double body_top = -h / 2 + h * rng.Uniform(0.55, 0.7), shoulder_top = h / 2 - neck_h;
  return {
      RevolveFull({{r - 0.003, -h / 2}, {r, -h / 2 + 0.003}, {r, body_top}, {neck_r, shoulder_top}},
                  20),
      RevolveFull({{neck_r, shoulder_top - 0.002}, {neck_r, h / 2}}, 12)};
}

// cans and jars: a cylinder with chamfered rims
std::vector<Part> MakeCan(Rng& rng) {
  const double r = rng.Uniform(0.025, 0.045), h = rng.Uniform(0.05, 0.13), c = 0.003;
  return {RevolveFull({{r - c, -h / 2}, {r, -h / 2 + c}, {r, h / 2 - c}, {r - c, h / 2}}, 20)};
}

// hand tools: a handle with a head (hammer), a blade (spatula) or a shaft (screwdriver)
std::vector<Part> MakeTool(Rng& rng) {
  const double handle = rng.Uniform(0.08, 0.12), hr = rng.Uniform(0.009, 0.016);
  // the handle lies along x from -handle to 0
  Part grip;
  for (int i = 0; i < 10; ++i) {
    const double a = 2 * kPi * i / 10;
    for (double x : {-handle, 0.0}) grip.emplace_back(x, hr * std::cos(a), hr * std::sin(a));
  }
  std::vector<Part> parts = {grip};
  switch (rng.Index(3)) {
    case 0: {  // hammer: a block across the handle's end
      const double len = rng.Uniform(0.05, 0.09), w = rng.Uniform(0.018, 0.03);
      parts.push_back(BoxPart({0, -len / 2, -w / 2}, {w * 1.2, len / 2, w / 2}));
      break;
    }
    case 1: {  // spatula: a flat blade
      const double len = rng.Uniform(0.05, 0.08), w = rng.Uniform(0.04, 0.06);
      const double t = rng.Uniform(0.005, 0.008);
      parts.push_back(BoxPart({0, -w / 2, -t / 2}, {len, w / 2, t / 2}));
      break;
    }
    default: {  // screwdriver: a thin shaft
      const double len = rng.Uniform(0.05, 0.08), r = rng.Uniform(0.004, 0.006);
      Part shaft;
      for (int i = 0; i < 8; ++i) {
        const double a = 2 * kPi * i / 8;
        for (double x : {0.0, len}) shaft.emplace_back(x, r * std::cos(a), r * std::sin(a));
      }
      parts.push_back(shaft);
      break;
    }
  }
  return parts;
}

// stones and irregular blobs: two or three overlapping random polytopes
std::vector<Part> MakeRock(Rng& rng) {
  std::vector<Part> parts;
  const int lumps = 2 + static_cast<int>(rng.Index(2));
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (int l = 0; l < lumps; ++l) {
    const Eigen::Vector3d semi(rng.Uniform(0.018, 0.04), rng.Uniform(0.015, 0.035),
                               rng.Uniform(0.012, 0.03));
    Part p;
    const int n = 10 + static_cast<int>(rng.Index(10));
    for (int i = 0; i < n; ++i) {
      Eigen::Vector3d d(rng.Normal(), rng.Normal(), rng.Normal());
      p.push_back(centre + semi.cwiseProduct(d.normalized()));
    }
    parts.push_back(std::move(p));
    // the next lump overlaps this one
    centre += Eigen::Vector3d(rng.Uniform(0.6, 0.9) * semi.x(), rng.Uniform(-0.5, 0.5) * semi.y(),
                              rng.Uniform(-0.3, 0.3) * semi.z());
  }
  return parts;
}

// bags and pouches: a flattened, boxy superellipsoid
std::vector<Part> MakeBag(Rng& rng) {
  const Eigen::Vector3d semi(rng.Uniform(0.04, 0.09), rng.Uniform(0.03, 0.065),
                             rng.Uniform(0.012, 0.03));
  return {Superellipsoid(semi, rng.Uniform(0.25, 0.5), rng.Uniform(0.3, 0.6), 8, 14)};
}

// ---------------------------------------------------------------- the family table

struct Family {
  const char* name;
  std::vector<Part> (*make)(Rng&);
  int weight;  // objects per 100 of the set
};

// the families and their shares. Household and warehouse objects are mostly boxes and
// packages, then bottles, cans and vessels, tools, bags and irregular items; balls and
// other rolling solids are few.
const std::vector<Family>& Families() {
  static const std::vector<Family> families = {{"box", MakeBox, 16},
                                               {"book", MakeBook, 8},
                                               {"blister", MakeBlister, 4},
                                               {"bag", MakeBag, 8},
                                               {"bottle", MakeBottle, 8},
                                               {"can", MakeCan, 6},
                                               {"cup", MakeCup, 4},
                                               {"mug", MakeMug, 4},
                                               {"bowl", MakeBowl, 3},
                                               {"plate", MakePlate, 3},
                                               {"tool", MakeTool, 8},
                                               {"rock", MakeRock, 4},
                                               {"polytope", MakePolytope, 4},
                                               {"superquadric", MakeSuperquadric, 3},
                                               {"cylinder", MakeCylinder, 3},
                                               {"l_shape", MakeLShape, 3},
                                               {"t_shape", MakeTShape, 3},
                                               {"cross", MakeCross, 2},
                                               {"ring", MakeRing, 2},
                                               {"capsule", MakeCapsule, 2},
                                               {"ellipsoid", MakeEllipsoid, 2}};
  return families;
}

// the family of each slot of a 100-object block: smooth weighted round robin, so every
// family appears in every block in its share, spread out rather than in runs
const std::vector<int>& FamilyBlock() {
  static const std::vector<int> block = [] {
    const std::vector<Family>& f = Families();
    int total = 0;
    for (const Family& family : f) total += family.weight;
    std::vector<int> current(f.size(), 0), out;
    for (int slot = 0; slot < total; ++slot) {
      size_t best = 0;
      for (size_t i = 0; i < f.size(); ++i) {
        current[i] += f[i].weight;
        if (current[i] > current[best]) best = i;
      }
      current[best] -= total;
      out.push_back(static_cast<int>(best));
    }
    return out;
  }();
  return block;
}

// a saturated colour from HSV
Eigen::Vector4f RandomColour(Rng& rng) {
  double h = rng.Uniform(0.0, 6.0), s = rng.Uniform(0.55, 0.95), v = rng.Uniform(0.5, 0.95);
  double c = v * s, x = c * (1 - std::abs(std::fmod(h, 2.0) - 1)), m = v - c;
  double r = 0, g = 0, b = 0;
  switch (static_cast<int>(h)) {
    case 0:
      r = c, g = x;
      break;
    case 1:
      r = x, g = c;
      break;
    case 2:
      g = c, b = x;
      break;
    case 3:
      g = x, b = c;
      break;
    case 4:
      r = x, b = c;
      break;
    default:
      r = c, b = x;
      break;
  }
  return Eigen::Vector4f(static_cast<float>(r + m), static_cast<float>(g + m),
                         static_cast<float>(b + m), 1.0f);
}

std::filesystem::path CacheRoot() {
  if (const char* env = std::getenv("MECHSEARCH_CACHE"); env && *env) return env;
  if (const char* xdg = std::getenv("XDG_CACHE_HOME"); xdg && *xdg) {
    return std::filesystem::path(xdg) / "mechsearch";
  }
  if (const char* home = std::getenv("HOME"); home && *home) {
    return std::filesystem::path(home) / ".cache" / "mechsearch";
  }
  return std::filesystem::temp_directory_path() / "mechsearch-cache";
}

}  // namespace

const std::vector<FamilyShare>& ProceduralFamilyShares() {
  static const std::vector<FamilyShare> shares = [] {
    std::vector<FamilyShare> out;
    int total = 0;
    for (const Family& f : Families()) total += f.weight;
    for (const Family& f : Families())
      out.push_back({f.name, static_cast<double>(f.weight) / total});
    return out;
  }();
  return shares;
}

const std::string& ProceduralFamilyOf(int index) {
  const std::vector<int>& block = FamilyBlock();
  return ProceduralFamilies()[static_cast<size_t>(
      block[static_cast<size_t>(index) % block.size()])];
}

const std::vector<std::string>& ProceduralFamilies() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> out;
    for (const Family& f : Families()) out.push_back(f.name);
    return out;
  }();
  return names;
}

ObjectModel GenerateObject(uint64_t seed, int index) {
  const std::vector<int>& block = FamilyBlock();
  const Family& family =
      Families()[static_cast<size_t>(block[static_cast<size_t>(index) % block.size()])];
  Rng rng(DeriveSeed(seed, static_cast<uint64_t>(index)));
  ObjectModel object;
  char name[64];
  std::snprintf(name, sizeof(name), "%s_%04d", family.name, index);
  object.name = name;
  object.family = family.name;
  object.source = "procedural seed=" + std::to_string(seed) + " index=" + std::to_string(index);
  object.hulls = family.make(rng);
  // the render mesh is the union of the parts' hulls, so what is seen is what collides
  std::vector<TriMesh> meshes;
  for (const Part& p : object.hulls) meshes.push_back(ConvexHullMesh(p));
  object.visual = ConcatenateMeshes(meshes);
  object.rgba = RandomColour(rng);
  object.mesh_volume = 0.0;  // parts are disjoint: the solid's volume is their sum
  SetMassFromHulls(object, rng.Uniform(250.0, 900.0));
  return object;
}

void GenerateObjectSet(const std::filesystem::path& dir, int count, uint64_t seed, int workers,
                       const std::function<void(int, int)>& progress) {
  if (count <= 0) throw std::invalid_argument("object count must be positive");
  if (workers <= 0) workers = HardwareWorkers();
  std::vector<ObjectSummary> summaries(static_cast<size_t>(count));
  std::mutex error_mutex;
  std::string error;
  // each worker takes the next index; results land in their own slot. A failed object is
  // reported after the rest are written
  WorkerPoolOptions pool;
  pool.workers = workers;
  pool.progress = progress;
  pool.progress_period_s = 0.2;
  ParallelFor(count, pool, [&](int i) {
    try {
      ObjectModel o = GenerateObject(seed, i);
      SaveObject(dir, o);
      summaries[static_cast<size_t>(i)] = Summarize(o);
    } catch (const std::exception& e) {
      std::lock_guard<std::mutex> lock(error_mutex);
      if (error.empty()) error = e.what();
    }
  });
  if (!error.empty()) throw std::runtime_error(error);
  WriteIndex(dir, std::move(summaries));
}

std::filesystem::path BuiltinObjectSetDir(int workers) {
  std::filesystem::path dir = CacheRoot() / "builtin-v2-seed0-1600";
  if (std::filesystem::exists(dir / "objects.json")) return dir;
  // generate into a sibling folder, then rename it into place in one step
  std::filesystem::path tmp = dir;
  tmp += ".partial." + std::to_string(::getpid());
  std::filesystem::remove_all(tmp);
  GenerateObjectSet(tmp, 1600, 0, workers);
  std::error_code ec;
  std::filesystem::rename(tmp, dir, ec);
  if (ec) {
    std::filesystem::remove_all(tmp);
    if (!std::filesystem::exists(dir / "objects.json")) {
      throw std::runtime_error(dir.string() +
                               ": cannot create the built-in object set: " + ec.message());
    }
  }
  return dir;
}

}  // namespace mechsearch
