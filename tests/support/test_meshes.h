// Closed test meshes shared by the model suites.
#pragma once

#include <cmath>
#include <numbers>

#include "mechsearch/models/mesh.h"

namespace mechsearch::testing {

// closed, outward box centred at c with sides s
inline TriMesh Box(const Eigen::Vector3d& s, const Eigen::Vector3d& c = Eigen::Vector3d::Zero()) {
  TriMesh m;
  for (int i = 0; i < 8; ++i) {
    m.vertices.push_back(c + 0.5 * Eigen::Vector3d(i & 1 ? s.x() : -s.x(), i & 2 ? s.y() : -s.y(),
                                                   i & 4 ? s.z() : -s.z()));
  }
  const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                           {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& q : quads) {
    m.faces.emplace_back(q[0], q[1], q[2]);
    m.faces.emplace_back(q[0], q[2], q[3]);
  }
  return m;
}

// torus around z: nu segments along the ring, nv around the tube (2 nu nv triangles)
inline TriMesh Torus(double major, double minor, int nu, int nv) {
  TriMesh m;
  for (int i = 0; i < nu; ++i) {
    double u = 2.0 * std::numbers::pi * i / nu;
    for (int j = 0; j < nv; ++j) {
      double v = 2.0 * std::numbers::pi * j / nv;
      double rho = major + minor * std::cos(v);
      m.vertices.emplace_back(rho * std::cos(u), rho * std::sin(u), minor * std::sin(v));
    }
  }
  auto id = [&](int i, int j) { return ((i + nu) % nu) * nv + (j + nv) % nv; };
  for (int i = 0; i < nu; ++i) {
    for (int j = 0; j < nv; ++j) {
      int a = id(i, j), b = id(i + 1, j), c = id(i + 1, j + 1), d = id(i, j + 1);
      m.faces.emplace_back(a, b, c);
      m.faces.emplace_back(a, c, d);
    }
  }
  return m;
}

// L-shaped prism: the L (0,0) (2,0) (2,1) (1,1) (1,2) (0,2) times s, extruded by h
inline TriMesh LShape(double s, double h) {
  const double xy[6][2] = {{0, 0}, {2, 0}, {2, 1}, {1, 1}, {1, 2}, {0, 2}};
  TriMesh m;
  for (int z = 0; z < 2; ++z) {
    for (const auto& p : xy) m.vertices.emplace_back(p[0] * s, p[1] * s, z * h);
  }
  // caps: fan from the reflex corner (3); bottom faces down, top faces up
  const int fan[4][3] = {{3, 4, 5}, {3, 5, 0}, {3, 0, 1}, {3, 1, 2}};
  for (const auto& t : fan) {
    m.faces.emplace_back(t[0], t[2], t[1]);
    m.faces.emplace_back(t[0] + 6, t[1] + 6, t[2] + 6);
  }
  for (int i = 0; i < 6; ++i) {
    int j = (i + 1) % 6;
    m.faces.emplace_back(i, j, j + 6);
    m.faces.emplace_back(i, j + 6, i + 6);
  }
  return m;
}

}  // namespace mechsearch::testing
