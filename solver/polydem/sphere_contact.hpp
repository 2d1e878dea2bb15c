// One contact between two spheres, shared by the sphere-sphere kernel and the cluster kernel (whose
// contact parts are spheres), so a single-sphere cluster and a sphere compute the same bits.
#pragma once

#include <cmath>

#include "polydem/contact_law.hpp"

namespace polydem {

struct SphereState {
  const double* center;    // m
  const double* velocity;  // m/s, of the material at the centre
  const double* omega;     // rad/s
  double radius;           // m
};

// Result of a touching pair: force on b (a receives -force) and the torques about each sphere's centre.
struct SphereContactForce {
  double force[3];
  double torque_a[3];
  double torque_b[3];
  double overlap;
};

// Returns false (and leaves `out` alone) when the spheres do not touch.
template <class Law>
bool sphere_contact(const SphereState& a, const SphereState& b, const typename Law::Coefficients& c,
                    double* spring, double dt, SphereContactForce& out) {
  const double dx = b.center[0] - a.center[0];
  const double dy = b.center[1] - a.center[1];
  const double dz = b.center[2] - a.center[2];
  const double ra = a.radius, rb = b.radius;
  const double reach = ra + rb;
  const double dist_sq = dx * dx + dy * dy + dz * dz;
  if (dist_sq >= reach * reach) return false;
  const double dist = std::sqrt(dist_sq);
  const double inv = dist > 0.0 ? 1.0 / dist : 0.0;
  const double n[3] = {dx * inv, dy * inv, dist > 0.0 ? dz * inv : 1.0};
  out.overlap = reach - dist;
  // Material velocity of each sphere at the contact point: v + w x (+-r n).
  const double *wa = a.omega, *wb = b.omega, *va = a.velocity, *vb = b.velocity;
  const double rel[3] = {
      vb[0] - va[0] - rb * (wb[1] * n[2] - wb[2] * n[1]) - ra * (wa[1] * n[2] - wa[2] * n[1]),
      vb[1] - va[1] - rb * (wb[2] * n[0] - wb[0] * n[2]) - ra * (wa[2] * n[0] - wa[0] * n[2]),
      vb[2] - va[2] - rb * (wb[0] * n[1] - wb[1] * n[0]) - ra * (wa[0] * n[1] - wa[1] * n[0])};
  double* f = out.force;
  Law::force(c, ContactKinematics{n, out.overlap, rel, ra * rb / reach}, spring, dt, f);
  // Torques about the centres: (r_a n) x (-f) and (-r_b n) x f.
  const double cx = n[1] * f[2] - n[2] * f[1], cy = n[2] * f[0] - n[0] * f[2], cz = n[0] * f[1] - n[1] * f[0];
  out.torque_a[0] = -ra * cx, out.torque_a[1] = -ra * cy, out.torque_a[2] = -ra * cz;
  out.torque_b[0] = -rb * cx, out.torque_b[1] = -rb * cy, out.torque_b[2] = -rb * cz;
  return true;
}

}  // namespace polydem
