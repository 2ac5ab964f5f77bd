// Parallel-jaw planner: top-down antipodal grasps. Grasp axes are sampled through points of
// the goal mask; the contacts are where the axis leaves the mask. A candidate is kept when
// the outline normals pass the friction-cone test, it fits the jaws, and the open fingers,
// their closing sweep and the palm clear the depth image; its quality is a product of
// factors, one per way a grasp fails physically (friction-cone margin, gravity's moment,
// grasp depth, contact separation, face or point contact, contact on an occluder's edge,
// finger clearance, a finger inside a cavity). The margins and scales are JawQualityParams.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "../src/planner_common.h"
#include "mechsearch/base/random.h"
#include "mechsearch/policies/planner.h"

namespace mechsearch {
namespace {

using planning::ObjectView;

// the projection of world points into the image (rows of the camera-from-world transform)
using CameraFromWorld = Eigen::Matrix<double, 3, 4>;

//---------------------------------- the goal mask -------------------------------------------------

// what the planner reads off the goal mask once per call
struct MaskShape {
  cv::Mat gx, gy;                 // gradient of the smoothed mask (the outward normal: minus it)
  std::vector<cv::Point> pixels;  // the mask's pixels, where candidate axes pass
  cv::Mat holes;                  // CV_8U, the mask's enclosed holes
  double minor = 0;               // rad, direction of the mask's minor axis in the image
};

// outline normals, pixels, holes and minor axis of a mask
MaskShape ReadMask(const cv::Mat& mask, const JawQualityParams& p) {
  MaskShape m;

  // outline normals from the smoothed mask's gradient (pointing outward)
  cv::Mat soft;
  mask.convertTo(soft, CV_32F, 1.0 / 255);
  cv::GaussianBlur(soft, soft, {p.normal_blur, p.normal_blur}, p.normal_sigma);
  cv::Sobel(soft, m.gx, CV_32F, 1, 0, 3);
  cv::Sobel(soft, m.gy, CV_32F, 0, 1, 3);
  cv::findNonZero(mask, m.pixels);

  // holes of the mask (a cup's or ring's opening seen from above): a finger placed in one
  // pinches a wall from inside the object's own cavity
  cv::Mat padded;
  cv::copyMakeBorder(mask, padded, 1, 1, 1, 1, cv::BORDER_CONSTANT, cv::Scalar(0));
  cv::floodFill(padded, cv::Point(0, 0), cv::Scalar(255));
  m.holes = ~padded(cv::Rect(1, 1, mask.cols, mask.rows));

  // the mask's minor axis: the narrow way across the object
  const cv::Moments mom = cv::moments(mask, true);
  m.minor = 0.5 * std::atan2(2 * mom.mu11, mom.mu20 - mom.mu02) + std::numbers::pi / 2;
  return m;
}

//---------------------------------- candidates ----------------------------------------------------

// a candidate grasp axis through a pixel of the mask, in the image
struct Candidate {
  cv::Point c;               // the pixel
  Eigen::Vector2d axis_img;  // unit direction
};

// candidate i: odd ones near the minor axis (the narrow way across), even ones any way.
// Two draws, the pixel first.
Candidate SampleCandidate(Rng& rng, int i, const MaskShape& m, const JawQualityParams& p) {
  const cv::Point c = m.pixels[rng.Index(m.pixels.size())];
  const double theta =
      i % 2 ? m.minor + p.axis_jitter * (rng.Uniform() - 0.5) : std::numbers::pi * rng.Uniform();
  return {c, Eigen::Vector2d(std::cos(theta), std::sin(theta))};
}

// the image direction out of contact `side`: against the axis for 0, along it for 1
Eigen::Vector2d Outward(const Eigen::Vector2d& axis_img, int side) {
  return side == 0 ? -axis_img : axis_img;
}

//---------------------------------- the outline walk ----------------------------------------------

// the pixel s steps along dir from pixel `origin` shifted by the sub-pixel `offset`; the
// offset is added before rounding (the contact walk starts on a pixel, with no offset)
cv::Point StepPixel(cv::Point origin, cv::Point2d offset, const Eigen::Vector2d& dir, int s) {
  return {origin.x + static_cast<int>(std::lround(offset.x + s * dir.x())),
          origin.y + static_cast<int>(std::lround(offset.y + s * dir.y()))};
}

// steps from the start along dir that stay on the mask, the last one on it
// (-1: still on it after max_walk steps, wider than the jaws)
int WalkToOutline(const cv::Mat& mask, cv::Point origin, cv::Point2d offset,
                  const Eigen::Vector2d& dir, int max_walk) {
  for (int s = 1; s <= max_walk; ++s) {
    const cv::Point q = StepPixel(origin, offset, dir, s);
    if (q.x < 0 || q.y < 0 || q.x >= mask.cols || q.y >= mask.rows || !mask.at<unsigned char>(q)) {
      return s - 1;
    }
  }
  return -1;
}

//---------------------------------- contacts ------------------------------------------------------

// a candidate's two contacts and its grasp axis in the world
struct Contacts {
  cv::Point ends[2];       // contact pixels, against the image axis and along it
  Eigen::Vector3d p[2];    // their world points
  Eigen::Vector3d axis;    // grasp axis in the table plane, unit, from p[0] to p[1]
  Eigen::Vector3d across;  // the table-plane direction normal to it
  double width = 0;        // m, contact separation in the table plane
};

// the contacts: where the axis leaves the mask either way (false: wider than the jaws)
bool FindContacts(const cv::Mat& mask, const Candidate& k, int max_walk, Contacts& g) {
  for (int side = 0; side < 2; ++side) {
    const Eigen::Vector2d dir = Outward(k.axis_img, side);
    const int steps = WalkToOutline(mask, k.c, cv::Point2d(), dir, max_walk);
    if (steps < 0) return false;
    g.ends[side] = StepPixel(k.c, cv::Point2d(), dir, steps);
  }
  return true;
}

// the contacts' world points and the axis between them (false: a width outside the range)
bool MeasureContacts(const Observation& obs, double min_width, double max_width, Contacts& g) {
  g.p[0] = planning::PointAt(obs, g.ends[0].x, g.ends[0].y);
  g.p[1] = planning::PointAt(obs, g.ends[1].x, g.ends[1].y);
  Eigen::Vector3d axis = g.p[1] - g.p[0];
  axis.z() = 0;
  g.width = axis.norm();
  if (g.width < min_width || g.width > max_width) return false;
  axis /= g.width;
  g.axis = axis;
  g.across = Eigen::Vector3d(-axis.y(), axis.x(), 0);
  return true;
}

// a contact facing a hole of the object means a finger inside its cavity
bool IntoCavity(const cv::Mat& holes, const Contacts& g, const Eigen::Vector2d& axis_img,
                int probe) {
  bool into_cavity = false;
  for (int side = 0; side < 2; ++side) {
    const cv::Point beyond = StepPixel(g.ends[side], cv::Point2d(), Outward(axis_img, side), probe);
    if (beyond.x >= 0 && beyond.y >= 0 && beyond.x < holes.cols && beyond.y < holes.rows &&
        holes.at<unsigned char>(beyond)) {
      into_cavity = true;
    }
  }
  return into_cavity;
}

// friction cone: the larger angle between an outline normal and the grasp axis out of its
// contact, rad (10: an outline without a normal)
double WorstNormalAngle(const MaskShape& m, const Eigen::Matrix3d& r, const Contacts& g) {
  double worst = 0;
  for (int side = 0; side < 2; ++side) {
    const cv::Point e = g.ends[side];
    Eigen::Vector3d n = r * Eigen::Vector3d(-m.gx.at<float>(e), -m.gy.at<float>(e), 0.0);
    n.z() = 0;
    if (n.norm() < 1e-6) return 10;
    n.normalize();
    const Eigen::Vector3d outward = side == 0 ? -g.axis : g.axis;
    worst = std::max(worst, std::acos(std::clamp(n.dot(outward), -1.0, 1.0)));
  }
  return worst;
}

//---------------------------------- depth-image checks --------------------------------------------

// the top of the object between the contacts, m: the highest of `samples` + 1 points
double TopBetween(const Observation& obs, const Contacts& g, int samples) {
  const cv::Point* ends = g.ends;
  double top = -1e9;
  for (int s = 0; s <= samples; ++s) {
    const int u = ends[0].x + (ends[1].x - ends[0].x) * s / samples;
    const int v = ends[0].y + (ends[1].y - ends[0].y) * s / samples;
    top = std::max(top, static_cast<double>(planning::HeightAt(obs, u, v)));
  }
  return top;
}

// the height seen under a world point, NaN where unknown
float HeightUnder(const Observation& obs, const CameraFromWorld& camera_from_world,
                  const Eigen::Vector3d& w) {
  const Eigen::Vector2d uv = obs.camera.Project(camera_from_world * w.homogeneous());
  return planning::HeightAt(obs, static_cast<int>(std::lround(uv.x())),
                            static_cast<int>(std::lround(uv.y())));
}

// heights the fingers pass over, m
struct FingerSweep {
  double below = 1e9;      // lowest beside the contacts, where the fingertips land
  double obstacle = -1e9;  // highest anywhere in the sweep
};

// fingers: each comes down open (half the opening from the centre) and sweeps in to its
// contact, so everything from the contact out to the open finger's back face (`sweep`
// from the contact) must be below the grasp height
FingerSweep SweepFingers(const Observation& obs, const CameraFromWorld& camera_from_world,
                         const Contacts& g, double sweep, double half_w,
                         const JawQualityParams& p) {
  FingerSweep f;
  for (int side = 0; side < 2; ++side) {
    const Eigen::Vector3d base = g.p[side];
    const Eigen::Vector3d out = side == 0 ? -g.axis : g.axis;
    for (double a = p.sweep_step; a <= sweep + 1e-9; a += p.sweep_step) {
      for (double b = -half_w; b <= half_w + 1e-9; b += p.sweep_step_across) {
        const float h = HeightUnder(obs, camera_from_world, base + a * out + b * g.across);
        if (!std::isfinite(h)) continue;
        if (std::abs(b) < p.contact_half_width && a < p.contact_reach) {
          f.below = std::min(f.below, static_cast<double>(h));
        }
        f.obstacle = std::max(f.obstacle, static_cast<double>(h));
      }
    }
  }
  return f;
}

// the palm, a finger length above the fingertips, spans the open jaws and the fingers
// (`palm_half` either side of the centre): the highest height under it, m
double PalmObstacle(const Observation& obs, const CameraFromWorld& camera_from_world,
                    const Contacts& g, const Eigen::Vector3d& mid, double palm_half, double half_w,
                    const JawQualityParams& p) {
  double palm_obstacle = -1e9;
  for (double a = -palm_half; a <= palm_half + 1e-9; a += p.palm_step) {
    for (double b = -half_w; b <= half_w + 1e-9; b += p.palm_step_across) {
      const float h = HeightUnder(obs, camera_from_world, mid + a * g.axis + b * g.across);
      if (std::isfinite(h)) palm_obstacle = std::max(palm_obstacle, static_cast<double>(h));
    }
  }
  return palm_obstacle;
}

// the outline under each finger's width: straight (a face the finger lies on) or curved (a
// point contact the object can turn about). The spread of five parallel walks to it, the
// larger of the two sides, m
double OutlineSpread(const cv::Mat& mask, const Candidate& k, double half_w_px, int max_walk,
                     double ppm) {
  const Eigen::Vector2d across_img(-k.axis_img.y(), k.axis_img.x());
  double spread = 0;
  for (int side = 0; side < 2; ++side) {
    const Eigen::Vector2d dir = Outward(k.axis_img, side);
    int lo = 1 << 20, hi = -1;
    for (double b : {-half_w_px, -0.5 * half_w_px, 0.0, 0.5 * half_w_px, half_w_px}) {
      const cv::Point2d from(k.c.x + b * across_img.x(), k.c.y + b * across_img.y());
      const int reach = WalkToOutline(mask, cv::Point(), from, dir, max_walk);
      if (reach < 0) {
        hi = lo + max_walk;
        break;
      }
      lo = std::min(lo, reach), hi = std::max(hi, reach);
    }
    spread = std::max(spread, (hi - lo) / ppm);
  }
  return spread;
}

// an outline that is another object's edge lying over the goal (the goal goes on beneath
// it) rather than the goal's own side: just beyond the contact is higher. The largest rise
// over the contact's height within `probe` pixels beyond, m (-1: none seen)
double OccluderStep(const Observation& obs, const Contacts& g, const Eigen::Vector2d& axis_img,
                    int probe) {
  double occluder_step = -1;
  for (int side = 0; side < 2; ++side) {
    const float h_edge = planning::HeightAt(obs, g.ends[side].x, g.ends[side].y);
    for (int k = 1; k <= probe; ++k) {
      const cv::Point q = StepPixel(g.ends[side], cv::Point2d(), Outward(axis_img, side), k);
      const float h = planning::HeightAt(obs, q.x, q.y);
      if (std::isfinite(h)) {
        occluder_step = std::max(occluder_step, static_cast<double>(h - h_edge));
      }
    }
  }
  return occluder_step;
}

//---------------------------------- quality -------------------------------------------------------

// what a feasible candidate's quality is computed from
struct GraspMeasures {
  double worst = 0;          // rad, the worse outline normal's angle to the axis
  double lever = 0;          // m, the centre of mass off the grasp axis
  double depth_in = 0;       // m, grasp depth below the object's top
  double width = 0;          // m, contact separation
  double spread = 0;         // m, of the outline under the fingers
  double occluder_step = 0;  // m, rise just beyond the contacts
  double clearance = 0;      // m, grasp height over what the fingers pass
  bool into_cavity = false;  // a finger inside the object's cavity
};

// the quality's factors, each in [0, 1], each a way the grasp fails physically
struct JawFactors {
  double fc = 0, com = 0, depth = 0, sep = 0, face = 0, edge = 0, clear = 0, cavity = 0;
};

// gravity's lever about the grasp axis: the centre of mass off the axis through the centre
double GravityLever(const Eigen::Vector3d& centroid, const Eigen::Vector3d& centre,
                    const Eigen::Vector3d& across) {
  const Eigen::Vector3d to_com = centroid - centre;
  return std::abs(to_com.head<2>().dot(across.head<2>()));
}

JawFactors QualityFactors(const GraspMeasures& g, double cone, const JawQualityParams& p) {
  JawFactors f;
  // friction-cone margin of the outline normals (slips when near the cone's edge)
  f.fc = 1.0 - g.worst / cone;
  // gravity's moment about the grasp axis (the object turns out of the jaws)
  f.com = std::exp(-g.lever / p.lever_scale);
  // how much of the object's side the fingers hold
  f.depth = std::min(1.0, g.depth_in / p.depth_scale);
  // friction at two contacts a width apart resists moments in proportion to it
  f.sep = std::min(1.0, g.width / p.separation_scale);
  // a finger lying on a straight face holds; on a curved outline it is a point contact
  f.face = std::exp(-g.spread / p.spread_scale);
  // a contact on an occluder's edge is not on the goal's side at all
  const double on_edge =
      std::clamp((g.occluder_step + p.edge_step_offset) / p.edge_step_range, 0.0, 1.0);
  f.edge = 1.0 - p.edge_penalty * on_edge;
  // fingers that pass neighbours by a few millimetres push them as they close
  f.clear =
      p.clear_floor + (1.0 - p.clear_floor) * std::clamp(g.clearance / p.clear_scale, 0.0, 1.0);
  f.cavity = g.into_cavity ? p.cavity_factor : 1.0;
  return f;
}

// the quality: the product of the factors
double Quality(const JawFactors& f) {
  return f.fc * f.com * f.depth * f.sep * f.face * f.edge * f.clear * f.cavity;
}

// the chosen grasp's reason: its factors and measures
std::string Note(const JawFactors& f, const GraspMeasures& g, double top) {
  char note[224];
  std::snprintf(note, sizeof(note),
                "fc=%.2f com=%.2f depth=%.3f sep=%.2f face=%.2f edge=%.2f clear=%.2f "
                "cavity=%.1f width=%.3f spread=%.4f occl=%.4f lever=%.4f gap=%.3f top=%.3f",
                f.fc, f.com, g.depth_in, f.sep, f.face, f.edge, f.clear, f.cavity, g.width,
                g.spread, g.occluder_step, g.lever, g.clearance, top);
  return note;
}

//---------------------------------- the planner ---------------------------------------------------

class ParallelJawPlanner final : public ActionPlanner {
 public:
  ParallelJawPlanner(const ToolSpec& tools, const PlannerConfig& c) : tools_(tools), config_(c) {
    config_.jaw_calibration.Validate();
  }
  Primitive primitive() const override { return Primitive::kParallelJaw; }

  Action Plan(const Observation& obs, const cv::Mat& mask, uint64_t seed) const override {
    std::string reason;
    std::optional<ObjectView> view = planning::ViewObject(obs, mask, reason);
    if (!view) return planning::NoAction(Primitive::kParallelJaw, reason);
    const PlanFrame frame = FrameOf(obs, *view);
    Rng rng(seed);
    Action best = planning::NoAction(Primitive::kParallelJaw,
                                     "no antipodal pair fits the 5 cm jaws with clear fingers");
    // how many candidates each check turned away (said in the reason when none passed)
    Rejections rejected;
    for (int i = 0; i < config_.samples; ++i) {
      const Candidate k = SampleCandidate(rng, i, frame.shape, config_.jaw);
      TryCandidate(obs, *view, frame, k, rejected, best);
    }
    if (!best.valid) {
      char counts[256];
      std::snprintf(counts, sizeof(counts),
                    " (of %d candidates: %d wider than the jaws, %d outside the width range, %d "
                    "outside the friction cone, %d unseen fingertips, %d too flat, %d fingers "
                    "on a neighbour, %d palm on a neighbour)",
                    config_.samples, rejected.wider, rejected.width, rejected.cone_out,
                    rejected.unseen, rejected.flat, rejected.finger_hit, rejected.palm_hit);
      best.reason += counts;
    }
    // the best candidate's quality as the fraction of such grasps that held
    if (best.valid) best.quality = config_.jaw_calibration(best.quality);
    return best;
  }

 private:
  // once per call: the mask's shape, the camera, the jaws' dimensions
  struct PlanFrame {
    double ppm = 0;
    MaskShape shape;
    Eigen::Matrix3d r;
    CameraFromWorld camera_from_world;
    double cone = 0;
    int max_walk = 0;
    double max_width = 0, half_w = 0, half_w_px = 0, palm_half = 0;
  };
  // the candidates each check turned away
  struct Rejections {
    int wider = 0, width = 0, cone_out = 0, unseen = 0, flat = 0, finger_hit = 0, palm_hit = 0;
  };

  PlanFrame FrameOf(const Observation& obs, const ObjectView& view) const {
    const JawQualityParams& p = config_.jaw;
    PlanFrame f;
    f.ppm = planning::PixelsPerMetre(obs, view.median_depth);
    f.shape = ReadMask(view.mask, p);
    f.r = obs.camera.world_from_camera.linear();
    f.camera_from_world = obs.camera.world_from_camera.inverse().matrix().topRows<3>();
    f.cone = std::atan(config_.friction);
    f.max_walk = static_cast<int>(tools_.jaw_opening * f.ppm * p.walk_reach) + p.walk_slack;
    f.max_width = tools_.jaw_opening - 2 * p.opening_margin;
    f.half_w = tools_.finger_width / 2;
    f.half_w_px = f.half_w * f.ppm;
    f.palm_half = tools_.jaw_opening / 2 + tools_.finger_thickness;
    return f;
  }

  // one candidate through every check; when it passes and beats `best`, it becomes it
  void TryCandidate(const Observation& obs, const ObjectView& view, const PlanFrame& f,
                    const Candidate& k, Rejections& rejected, Action& best) const {
    const JawQualityParams& p = config_.jaw;
    // contacts that fit the jaws, with outline normals inside the friction cone
    Contacts g;
    if (!FindContacts(view.mask, k, f.max_walk, g)) {  // wider than the jaws
      ++rejected.wider;
      return;
    }
    if (!MeasureContacts(obs, p.min_width, f.max_width, g)) {
      ++rejected.width;
      return;
    }
    const bool into_cavity = IntoCavity(f.shape.holes, g, k.axis_img, p.cavity_probe);
    const double worst = WorstNormalAngle(f.shape, f.r, g);
    if (worst > f.cone) {
      ++rejected.cone_out;
      return;
    }

    // grasp height: below the top of the object between the contacts, above what
    // surrounds it
    const double top = TopBetween(obs, g, p.top_samples);
    const double sweep =
        std::max(0.0, tools_.jaw_opening / 2 - g.width / 2) + tools_.finger_thickness;
    const FingerSweep fingers = SweepFingers(obs, f.camera_from_world, g, sweep, f.half_w, p);
    if (fingers.below > 1e8) {  // nothing seen where the fingertips land
      ++rejected.unseen;
      return;
    }
    // fingertips stop floor_margin (8 mm) above what is beside the object: lower, they scrape
    // the floor (or the object underneath) as they close and the grasp is lost (measured:
    // 74-82% of jaw grasps held with under 5 mm to spare, 99% with 8-12 mm)
    const double depth_in = std::min(p.max_depth, top - fingers.below - p.floor_margin);
    if (depth_in < p.min_depth) {  // too flat to pinch
      ++rejected.flat;
      return;
    }
    const double grasp_z = top - depth_in;
    // fingers land on something higher than the grasp height: a collision
    const double clearance = grasp_z - fingers.obstacle;
    if (clearance < -p.finger_overlap) {
      ++rejected.finger_hit;
      return;
    }
    // the palm would hit what is under it
    const Eigen::Vector3d centre = 0.5 * (g.p[0] + g.p[1]);
    const double palm_top =
        PalmObstacle(obs, f.camera_from_world, g, centre, f.palm_half, f.half_w, p);
    if (palm_top > grasp_z + tools_.finger_length - p.palm_clearance) {
      ++rejected.palm_hit;
      return;
    }

    // the quality
    GraspMeasures m;
    m.worst = worst;
    m.lever = GravityLever(view.centroid, centre, g.across);
    m.depth_in = depth_in;
    m.width = g.width;
    m.spread = OutlineSpread(view.mask, k, f.half_w_px, f.max_walk, f.ppm);
    m.occluder_step = OccluderStep(obs, g, k.axis_img, p.occluder_probe);
    m.clearance = clearance;
    m.into_cavity = into_cavity;
    const JawFactors factors = QualityFactors(m, f.cone, p);
    const double q = Quality(factors);

    // the best so far
    if (!best.valid || q > best.quality) {
      best.valid = true;
      best.reason = Note(factors, m, top);
      best.quality = q;
      best.position = Eigen::Vector3d(centre.x(), centre.y(), grasp_z);
      best.direction = g.axis;
      best.width = g.width;
      best.pixel_u = k.c.x;
      best.pixel_v = k.c.y;
    }
  }

 private:
  ToolSpec tools_;
  PlannerConfig config_;
};

}  // namespace

std::unique_ptr<ActionPlanner> MakeParallelJawPlanner(const ToolSpec& tools,
                                                      const PlannerConfig& config) {
  return std::make_unique<ParallelJawPlanner>(tools, config);
}

}  // namespace mechsearch
