// The force of one polyhedron contact from its contact points (approach #2), shared by polyhedron pairs
// and polyhedron-wall contacts. See solver/DESIGN.md, "Polyhedra", for the model and why.
//
// The pair's force and moment are the mean of the point forces and moments (Hoehner et al. 2012, eqs.
// 7-8), each point with the paper's overlap -g (the same at every point, so the normal force's magnitude
// is continuous and a flat face rests at m g / k_n), its own relative velocity and its own tangential
// spring (so a face in contact resists twisting and rocking by friction and damping). The mean is
// weighted by each point's local overlap, the length of the normal line through the point that lies
// inside both bodies: with equal weights a cube rocking on a face by less than overlap / edge feels its
// force at the face centre, with no restoring moment, and the point of application jumps when a corner
// leaves. Measured: a tilted landing never came to rest and a 3 degree tilted face impact gained 71 %
// energy. With the weights a lifting corner fades out of the mean continuously.
#pragma once

#include <cstdint>
#include <vector>

#include "polydem/common_plane.hpp"
#include "polydem/contact_law.hpp"
#include "polydem/contact_points.hpp"
#include "polydem/world.hpp"

namespace polydem {

// Length of the line p + s n (n unit) that lies inside both bodies (m), 0 if it misses either; faces are
// widened by `tolerance` (m) so points on an edge of both, as in Fig. 5, count.
double overlap_along_normal(const PolyhedronView& a, const PolyhedronView& b, const Vec3& p, const Vec3& n,
                            double tolerance);

// The key of a contact point's spring: which features made it (contact_points.hpp), plus `salt` (a wall
// triangle), so the spring follows the point from step to step.
inline std::uint64_t point_key(const ContactPoint& p, std::uint64_t salt = 0) {
  return (salt << 40) | (static_cast<std::uint64_t>(p.source) << 36) |
         (static_cast<std::uint64_t>(p.feature_a + 1) << 18) | static_cast<std::uint64_t>(p.feature_b + 1);
}

struct PatchPoint {
  Vec3 position;  // m
  double weight;  // >= 0
  std::uint64_t key;
};

struct PatchForce {
  Vec3 force;     // N, on body b (a gets -force)
  Vec3 torque_a;  // N m, about a's centre of mass
  Vec3 torque_b;  // N m, about b's centre of mass
};

// Weighted mean of the point forces (weights not all zero). `velocity_at(x)` is the velocity of b's
// material minus a's at x. Springs are looked up by key in `old` and written to `fresh` (appended).
template <class Law, class VelocityAt>
PatchForce patch_force(const typename Law::Coefficients& coeff, const PatchPoint* points, int count,
                       const Vec3& normal, double overlap, double radius, const Vec3& centre_a,
                       const Vec3& centre_b, const VelocityAt& velocity_at,
                       const std::vector<PointSpring>& old, std::vector<PointSpring>& fresh, double dt) {
  double total = 0.0;
  for (int i = 0; i < count; ++i) total += points[i].weight;
  PatchForce out{Vec3::Zero(), Vec3::Zero(), Vec3::Zero()};
  for (int i = 0; i < count; ++i) {
    const PatchPoint& p = points[i];
    Vec3 spring = find_spring(old.data(), old.size(), p.key);
    const Vec3 rel = velocity_at(p.position);
    Vec3 f;
    Law::force(coeff, ContactKinematics{normal.data(), overlap, rel.data(), radius}, spring.data(), dt,
               f.data());
    fresh.push_back(PointSpring{p.key, spring});
    if (p.weight == 0.0) continue;
    f *= p.weight / total;
    out.force += f;
    out.torque_a += (p.position - centre_a).cross(-f);
    out.torque_b += (p.position - centre_b).cross(f);
  }
  return out;
}

}  // namespace polydem
