#include <algorithm>
#include <cstdio>
#include <sstream>
#include <stdexcept>

#include <mujoco/mujoco.h>

#include "mechsearch/sim/scene.h"

namespace mechsearch {
namespace {

// shortest round-trip decimal for a double, so MJCF text reproduces the numbers exactly
std::string Num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.9g", v);
  return buf;
}

std::string Vec(const Eigen::Vector3d& v) {
  return Num(v.x()) + " " + Num(v.y()) + " " + Num(v.z());
}

std::string Rgba(const Eigen::Vector4f& c) {
  return Num(c[0]) + " " + Num(c[1]) + " " + Num(c[2]) + " " + Num(c[3]);
}

std::string Quat(const Eigen::Quaterniond& q) {
  Eigen::Quaterniond n = q.normalized();
  return Num(n.w()) + " " + Num(n.x()) + " " + Num(n.y()) + " " + Num(n.z());
}

void AppendPoints(std::ostringstream& out, const std::vector<Eigen::Vector3d>& pts) {
  for (size_t i = 0; i < pts.size(); ++i) {
    if (i) out << ' ';
    out << Num(pts[i].x()) << ' ' << Num(pts[i].y()) << ' ' << Num(pts[i].z());
  }
}

}  // namespace

int ConstraintRowsPerContact(const PhysicsOptions& physics) {
  const int condim = std::max(physics.condim, physics.floor_condim);
  return std::max(1, physics.cone == "elliptic" ? condim : 2 * (condim - 1));
}

namespace {

// contact and constraint buffers: the caller's, else sized from the collision parts
struct ContactBuffers {
  int nconmax = 0, njmax = 0;
};

ContactBuffers SizeContactBuffers(const SceneSpec& scene) {
  int hulls = 0;
  for (const PlacedObject& o : scene.objects) hulls += static_cast<int>(o.model->hulls.size());
  ContactBuffers b;
  b.nconmax = scene.physics.nconmax > 0 ? scene.physics.nconmax : 40 + 4 * hulls;
  const int rows = ConstraintRowsPerContact(scene.physics);
  b.njmax = scene.physics.njmax > 0 ? scene.physics.njmax : rows * b.nconmax;
  return b;
}

// compiler, solver, buffer sizes, visual settings and the geom defaults
void AppendOptions(std::ostringstream& x, const SceneSpec& scene) {
  const ContactBuffers buffers = SizeContactBuffers(scene);
  const int off_w = std::max(scene.render_width, scene.camera.width);
  const int off_h = std::max(scene.render_height, scene.camera.height);
  x << "  <compiler angle=\"radian\" boundmass=\"1e-6\" boundinertia=\"1e-12\"/>\n";
  x << "  <option timestep=\"" << Num(scene.physics.timestep) << "\" iterations=\""
    << scene.physics.iterations << "\" solver=\"" << scene.physics.solver << "\" tolerance=\""
    << Num(scene.physics.tolerance) << "\" cone=\"" << scene.physics.cone << "\" impratio=\""
    << Num(scene.physics.impratio) << "\" jacobian=\"" << scene.physics.jacobian
    << "\" noslip_iterations=\"" << scene.physics.noslip_iterations << "\">\n";
  auto flag = [](bool on) { return on ? "enable" : "disable"; };
  x << "    <flag multiccd=\"" << flag(scene.physics.multiccd) << "\" nativeccd=\""
    << flag(scene.physics.nativeccd) << "\" island=\"" << flag(scene.physics.islands)
    << "\" sleep=\"" << flag(scene.physics.sleep) << "\"/>\n  </option>\n";
  // one arena holds the contacts, the constraint rows and the solver's stack; size it for the
  // capacities above: the stack the Newton solver needs (about nefc x nv plus nv^2 numbers),
  // a contact record each and each row's own arrays (its dense Jacobian row and a few dozen
  // scalars), with 4 MB to spare
  const long nv = 6L * static_cast<long>(scene.objects.size()) + 12;
  const long stack = 8L * (4L * (static_cast<long>(buffers.njmax) * nv + nv * nv));
  const long contacts = static_cast<long>(buffers.nconmax) * static_cast<long>(sizeof(mjContact));
  const long rows = static_cast<long>(buffers.njmax) * 8L * (2L * nv + 40L);
  const long kib = (stack + contacts + rows) / 1024 + 4096;
  x << "  <size memory=\"" << kib << "K\"/>\n";
  // explicit clip planes so depth converts exactly: near = znear * extent
  x << "  <statistic extent=\"1\" center=\"0 0 0.1\"/>\n";
  x << "  <visual>\n    <global offwidth=\"" << off_w << "\" offheight=\"" << off_h << "\"/>\n";
  x << "    <quality offsamples=\"0\" shadowsize=\"1024\"/>\n";
  x << "    <map znear=\"0.05\" zfar=\"4\"/>\n";
  x << "    <headlight ambient=\"0.35 0.35 0.35\" diffuse=\"0.4 0.4 0.4\" specular=\"0.1 0.1 "
       "0.1\"/>\n";
  x << "  </visual>\n";
  x << "  <default>\n    <geom friction=\"" << Num(scene.physics.friction) << " 0.005 "
    << Num(scene.physics.rolling_friction) << "\" condim=\"" << scene.physics.condim
    << "\" solref=\"0.01 1\"/>\n";
  x << "    <default class=\"hull\"><geom type=\"mesh\" group=\"" << kHullGeomGroup
    << "\" rgba=\"1 1 1 0\"/></default>\n";
  x << "    <default class=\"visual\"><geom type=\"mesh\" group=\"0\" contype=\"0\" "
       "conaffinity=\"0\"/></default>\n";
  x << "  </default>\n";
}

// meshes: one visual mesh and one hull mesh per part, vertices inline
void AppendAssets(std::ostringstream& x, const SceneSpec& scene) {
  x << "  <asset>\n";
  for (size_t i = 0; i < scene.objects.size(); ++i) {
    const ObjectModel& m = *scene.objects[i].model;
    x << "    <mesh name=\"o" << i << "_v\" vertex=\"";
    AppendPoints(x, m.visual.vertices);
    x << "\" face=\"";
    for (size_t f = 0; f < m.visual.faces.size(); ++f) {
      if (f) x << ' ';
      x << m.visual.faces[f][0] << ' ' << m.visual.faces[f][1] << ' ' << m.visual.faces[f][2];
    }
    x << "\"/>\n";
    for (size_t h = 0; h < m.hulls.size(); ++h) {
      x << "    <mesh name=\"o" << i << "_h" << h << "\" vertex=\"";
      AppendPoints(x, m.hulls[h]);
      x << "\"/>\n";
    }
  }
  x << "  </asset>\n";
}

// the key light, and the camera: MuJoCo looks along its -z with y up; OpenCV's frame is
// (x, -y, -z) of it
void AppendLightAndCamera(std::ostringstream& x, const Camera& cam) {
  x << "    <light name=\"key\" directional=\"true\" castshadow=\"false\" pos=\"0.3 -0.3 2\" "
       "dir=\"-0.15 0.15 -1\" diffuse=\"0.55 0.55 0.55\"/>\n";
  const Eigen::Matrix3d r = cam.world_from_camera.linear();
  x << "    <camera name=\"overhead\" pos=\"" << Vec(cam.world_from_camera.translation())
    << "\" xyaxes=\"" << Vec(r.col(0)) << " " << Vec(-r.col(1)) << "\" fovy=\""
    << Num(cam.FovyDegrees()) << "\"/>\n";
}

// the bin: a floor plane (multi-point contacts) inside four walls
void AppendBin(std::ostringstream& x, const BinSpec& b, const PhysicsOptions& physics) {
  const double hx = b.length / 2, hy = b.width / 2, hw = b.wall / 2, hz = b.height / 2;
  x << "    <body name=\"bin\">\n";
  x << "      <geom name=\"bin_floor\" type=\"plane\" condim=\"" << physics.floor_condim
    << "\" size=\"" << Num(hx) << " " << Num(hy) << " 0.05\" rgba=\"" << Rgba(b.rgba) << "\"/>\n";
  x << "      <geom name=\"bin_floor_under\" type=\"box\" pos=\"0 0 " << Num(-hw) << "\" size=\""
    << Num(hx) << " " << Num(hy) << " " << Num(hw) << "\" contype=\"0\" conaffinity=\"0\" rgba=\""
    << Rgba(b.rgba) << "\"/>\n";
  const char* names[4] = {"bin_wall_xn", "bin_wall_xp", "bin_wall_yn", "bin_wall_yp"};
  for (int w = 0; w < 4; ++w) {
    double sx = w < 2 ? hw : hx, sy = w < 2 ? hy : hw;
    double px = w == 0 ? -hx + hw : w == 1 ? hx - hw : 0.0;
    double py = w == 2 ? -hy + hw : w == 3 ? hy - hw : 0.0;
    x << "      <geom name=\"" << names[w] << "\" type=\"box\" pos=\"" << Num(px) << " " << Num(py)
      << " " << Num(hz) << "\" size=\"" << Num(sx) << " " << Num(sy) << " " << Num(hz)
      << "\" rgba=\"" << Rgba(b.rgba) << "\"/>\n";
  }
  x << "    </body>\n";
}

// the objects: a free body each with explicit inertia, hull geoms and a visual geom
void AppendObjects(std::ostringstream& x, const SceneSpec& scene) {
  for (size_t i = 0; i < scene.objects.size(); ++i) {
    const PlacedObject& p = scene.objects[i];
    const ObjectModel& m = *p.model;
    const Eigen::Matrix3d& I = m.inertia;
    x << "    <body name=\"" << ObjectBodyName(static_cast<int>(i)) << "\" pos=\""
      << Vec(p.position) << "\" quat=\"" << Quat(p.orientation) << "\">\n";
    x << "      <joint type=\"free\" name=\"" << ObjectBodyName(static_cast<int>(i))
      << "_joint\" damping=\"" << Num(scene.physics.object_damping) << "\"/>\n";
    x << "      <inertial pos=\"0 0 0\" mass=\"" << Num(m.mass) << "\" fullinertia=\""
      << Num(I(0, 0)) << " " << Num(I(1, 1)) << " " << Num(I(2, 2)) << " " << Num(I(0, 1)) << " "
      << Num(I(0, 2)) << " " << Num(I(1, 2)) << "\"/>\n";
    for (size_t h = 0; h < m.hulls.size(); ++h) {
      x << "      <geom class=\"hull\" mesh=\"o" << i << "_h" << h << "\"/>\n";
    }
    x << "      <geom class=\"visual\" mesh=\"o" << i << "_v\" rgba=\"" << Rgba(m.rgba) << "\"/>\n";
    x << "    </body>\n";
  }
}

// the tools: suction cup, parallel-jaw gripper (two motorised fingers), pusher
void AppendTools(std::ostringstream& x, const ToolSpec& t) {
  const double half_open = t.jaw_opening / 2, ft = t.finger_thickness / 2, fl = t.finger_length / 2;
  x << "    <body name=\"" << kCupBody << "\" mocap=\"true\" pos=\"" << Vec(ToolParkingSpot(0))
    << "\">\n";
  x << "      <geom name=\"cup\" type=\"cylinder\" size=\"" << Num(t.cup_radius)
    << " 0.008\" pos=\"0 0 0.008\" rgba=\"0.9 0.9 0.9 1\"/>\n";
  x << "      <geom name=\"cup_shaft\" type=\"cylinder\" size=\"0.006 0.1\" pos=\"0 0 0.116\" "
       "rgba=\"0.6 0.6 0.6 1\"/>\n";
  x << "    </body>\n";
  // the gripper is a dynamic body welded to a mocap target, so its motion has real
  // velocities and friction at the fingers can carry an object (a teleported mocap
  // body would slide past it)
  x << "    <body name=\"" << kPalmTargetBody << "\" mocap=\"true\" pos=\""
    << Vec(ToolParkingSpot(1)) << "\"/>\n";
  x << "    <body name=\"" << kPalmBody << "\" pos=\"" << Vec(ToolParkingSpot(1)) << "\">\n";
  x << "      <freejoint name=\"tool_palm_joint\"/>\n";
  x << "      <geom name=\"palm\" type=\"box\" size=\"" << Num(half_open + 2 * ft + 0.005) << " "
    << Num(t.finger_width / 2) << " 0.01\" pos=\"0 0 " << Num(t.finger_length + 0.01)
    << "\" mass=\"0.5\" rgba=\"0.3 0.3 0.35 1\"/>\n";
  for (int side = 0; side < 2; ++side) {
    const double sign = side == 0 ? -1.0 : 1.0;
    x << "      <body name=\"finger_body_" << side << "\">\n";
    x << "        <joint name=\"" << kFingerJoints[side] << "\" type=\"slide\" axis=\"" << Num(sign)
      << " 0 0\" range=\"0 " << Num(half_open) << "\" limited=\"true\" damping=\""
      << Num(t.finger_damping) << "\" armature=\"" << Num(t.finger_armature)
      << "\" solreflimit=\"0.008 1\" solimplimit=\"0.95 0.99 0.001\"/>\n";
    // stiff finger contacts (their solref/solimp win the mix with an object's defaults)
    x << "        <geom name=\"finger_" << side << "\" type=\"box\" size=\"" << Num(ft) << " "
      << Num(t.finger_width / 2) << " " << Num(fl) << "\" pos=\"" << Num(sign * ft) << " 0 "
      << Num(fl)
      << "\" mass=\"0.05\" solref=\"0.008 1\" solimp=\"0.95 0.99 0.001\" solmix=\"100\" rgba=\"0.3 "
         "0.3 0.35 1\"/>\n";
    x << "      </body>\n";
  }
  x << "    </body>\n";
  x << "    <body name=\"" << kPusherBody << "\" mocap=\"true\" pos=\"" << Vec(ToolParkingSpot(2))
    << "\">\n";
  x << "      <geom name=\"pusher\" type=\"box\" size=\"" << Num(t.pusher_size / 2) << " "
    << Num(t.pusher_size / 2) << " 0.04\" pos=\"0 0 0.04\" rgba=\"0.3 0.3 0.35 1\"/>\n";
  x << "    </body>\n";
}

// the tools' constraints: suction welds, the palm drive, the finger coupling and motors
void AppendToolConstraints(std::ostringstream& x, const SceneSpec& scene) {
  // suction: one inactive weld per object, switched on when the cup seals on it
  x << "  <equality>\n";
  for (size_t i = 0; i < scene.objects.size(); ++i) {
    x << "    <weld name=\"suction_" << i << "\" body1=\"" << kCupBody << "\" body2=\""
      << ObjectBodyName(static_cast<int>(i)) << "\" active=\"false\" solref=\"0.01 1\"/>\n";
  }
  // the compliant seal: a point constraint at the seal (the bellows' spring acts beside it)
  for (size_t i = 0; i < scene.objects.size(); ++i) {
    x << "    <connect name=\"seal_" << i << "\" body1=\"" << kCupBody << "\" body2=\""
      << ObjectBodyName(static_cast<int>(i))
      << "\" anchor=\"0 0 0\" active=\"false\" solref=\"0.01 1\"/>\n";
  }
  x << "    <weld name=\"palm_drive\" body1=\"" << kPalmTargetBody << "\" body2=\"" << kPalmBody
    << "\" relpose=\"0 0 0 1 0 0 0\" solref=\"0.01 1\"/>\n";
  // the fingers move symmetrically, as in a real parallel-jaw gripper
  x << "    <joint name=\"finger_coupling\" joint1=\"" << kFingerJoints[0] << "\" joint2=\""
    << kFingerJoints[1] << "\" polycoef=\"0 1 0 0 0\"/>\n";
  x << "  </equality>\n";
  // finger motors: positive opens, negative squeezes (newtons)
  x << "  <actuator>\n";
  for (int side = 0; side < 2; ++side) {
    x << "    <motor name=\"" << kFingerActuators[side] << "\" joint=\"" << kFingerJoints[side]
      << "\" ctrllimited=\"true\" ctrlrange=\"-100 100\"/>\n";
  }
  x << "  </actuator>\n";
}

}  // namespace

std::string ObjectBodyName(int index) { return "obj_" + std::to_string(index); }

Eigen::Vector3d ToolParkingSpot(int tool) { return {-20.0, -20.0 - 2.0 * tool, 1.0}; }

std::string BuildMjcf(const SceneSpec& scene) {
  const Camera& cam = scene.camera;
  if (std::abs(cam.fx - cam.fy) > 1e-9)
    throw std::invalid_argument("camera: MuJoCo renders fx = fy only");
  std::ostringstream x;
  x << "<mujoco model=\"mechsearch_heap\">\n";
  AppendOptions(x, scene);
  AppendAssets(x, scene);
  x << "  <worldbody>\n";
  AppendLightAndCamera(x, cam);
  AppendBin(x, scene.bin, scene.physics);
  AppendObjects(x, scene);
  if (scene.tools.include) AppendTools(x, scene.tools);
  x << "  </worldbody>\n";
  if (scene.tools.include) AppendToolConstraints(x, scene);
  x << "</mujoco>\n";
  return x.str();
}

}  // namespace mechsearch
