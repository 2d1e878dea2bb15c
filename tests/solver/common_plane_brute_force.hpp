// The exact common plane by brute force, and random rotations, shared by the common-plane tests and
// bench-plane-query (which measures each method's gap error against it).
//
// The brute force is exact: for separated convex bodies the best normal is the direction of the closest
// pair of features (vertex-vertex, edge-vertex, edge-edge or vertex-face), for overlapping ones a face
// normal or an edge-edge cross product (separating-axis theorem). So max g over
//   all face normals of A, minus all face normals of B, +-(e_A x e_B) for all edge pairs,
//   all vertex-vertex directions and all edge-vertex shortest links (both ways)
// is the maximum of g. A dense sampling of the sphere (Fibonacci lattice) checks the brute force itself:
// it can only find lower values.
#pragma once

#include <algorithm>
#include <cmath>

#include "polydem/common_plane.hpp"
#include "polydem/random.hpp"

namespace polydem {

inline Vec3 gaussian3(SplitMix64& rng) {
  auto g = [&] {
    const double u1 = 1.0 - rng.uniform(), u2 = rng.uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * kPi * u2);
  };
  return three_draws<Vec3>(g);
}

inline Vec3 random_unit(SplitMix64& rng) {
  return gaussian3(rng).normalized();
}

inline Mat3 random_rotation(SplitMix64& rng) {
  const Vec3 a = gaussian3(rng);
  const Vec3 b = gaussian3(rng);
  Eigen::Vector4d q(a.x(), a.y(), a.z(), b.x());
  q.normalize();
  return Quat(q[0], q[1], q[2], q[3]).toRotationMatrix();
}

struct BruteForce {
  Vec3 normal = Vec3::UnitZ();
  double gap = -1e300;
  double dense_gap = -1e300;  // best over `dense` sampled normals (-1e300 when dense = 0)
};

inline BruteForce brute_force(const PolyhedronView& a, const PolyhedronView& b, int dense = 4000) {
  BruteForce r;
  auto consider = [&](Vec3 n) {
    const double len = n.norm();
    if (!(len > 1e-300)) return;
    n /= len;
    const double g = common_plane_gap(a, b, n);
    if (g > r.gap) {
      r.gap = g;
      r.normal = n;
    }
  };
  for (int f = 0; f < a.shape->face_count(); ++f) consider(a.face_normal(f));
  for (int f = 0; f < b.shape->face_count(); ++f) consider(-b.face_normal(f));
  auto dir = [](const PolyhedronView& v, const PolyhedronEdge& e) {
    return Vec3(v.vertices[e.vertices[1]] - v.vertices[e.vertices[0]]);
  };
  for (const PolyhedronEdge& ea : a.shape->edges())
    for (const PolyhedronEdge& eb : b.shape->edges()) {
      const Vec3 c = dir(a, ea).cross(dir(b, eb));
      consider(c);
      consider(-c);
    }
  for (const Vec3& x : a.vertices)
    for (const Vec3& y : b.vertices) consider(y - x);
  for (const PolyhedronEdge& ea : a.shape->edges()) {
    const Vec3 d = dir(a, ea), x0 = a.vertices[ea.vertices[0]];
    for (const Vec3& y : b.vertices) consider((y - x0) - ((y - x0).dot(d) / d.squaredNorm()) * d);
  }
  for (const PolyhedronEdge& eb : b.shape->edges()) {
    const Vec3 d = dir(b, eb), y0 = b.vertices[eb.vertices[0]];
    for (const Vec3& x : a.vertices) consider((y0 - x) - ((y0 - x).dot(d) / d.squaredNorm()) * d);
  }
  for (int i = 0; i < dense; ++i) {
    const double z = 1.0 - (2.0 * i + 1.0) / dense;
    const double rho = std::sqrt(1.0 - z * z), phi = i * kPi * (3.0 - std::sqrt(5.0));
    r.dense_gap =
        std::max(r.dense_gap, common_plane_gap(a, b, Vec3(rho * std::cos(phi), rho * std::sin(phi), z)));
  }
  return r;
}

}  // namespace polydem
