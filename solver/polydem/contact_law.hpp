// The force laws, as pure functions of one contact point's geometry and history. Every pair kind
// (sphere-sphere, sphere-wall, and later cluster and polyhedron contact points) calls the same function,
// so the physics is written once.
//
// Normal: linear spring-dashpot, F_n = k_n delta - c_n v_n, with c_n from the restitution coefficient
// (paper-numbers.md 7e, eq. E2). The force is not clipped at zero: the closed-form relation between e
// and c_n assumes it is not, and it is what LIGGGHTS' hooke model does too.
// Tangential: Cundall & Strack (1979) incremental spring, rotated into the current tangent plane each
// step, capped by Coulomb friction mu |F_n| with the spring reset to the sliding value. No tangential
// dashpot (Hoehner et al. 2012, 2.1).
#pragma once

#include <algorithm>
#include <cmath>

#include "polydem/types.hpp"

namespace polydem {

// Coefficients of one pair of templates (or a template and the walls), precomputed once per scene.
struct ContactCoefficients {
  double normal_stiffness = 0.0;      // k_n, N/m
  double normal_damping = 0.0;        // c_n, N s/m
  double tangential_stiffness = 0.0;  // k_t, N/m
  double friction = 0.0;              // mu
};

// Force on body B at one contact point. `normal` is the unit normal from A to B, `overlap` > 0 the
// penetration depth, `relative_velocity` the velocity of B's material point minus A's at the contact.
// `spring` is the tangential spring displacement carried in the contact history; it is updated.
//
// Written component by component: with Eigen's 3-vectors GCC mixes two-lane and scalar operations and
// stalls on store-to-load forwarding, which cost a fifth of the sphere-sphere kernel (measured with perf).
inline void contact_force(const ContactCoefficients& c, const double* normal, double overlap,
                          const double* relative_velocity, double* spring, double dt, double* force) {
  const double nx = normal[0], ny = normal[1], nz = normal[2];
  const double vx = relative_velocity[0], vy = relative_velocity[1], vz = relative_velocity[2];
  const double normal_speed = vx * nx + vy * ny + vz * nz;
  const double normal_magnitude = c.normal_stiffness * overlap - c.normal_damping * normal_speed;

  double sx = spring[0], sy = spring[1], sz = spring[2];
  // Rotate the stored spring into the current tangent plane, keeping its length.
  const double old_length_sq = sx * sx + sy * sy + sz * sz;
  if (old_length_sq > 0.0) {
    const double sn = sx * nx + sy * ny + sz * nz;
    sx -= sn * nx, sy -= sn * ny, sz -= sn * nz;
    const double new_length_sq = sx * sx + sy * sy + sz * sz;
    if (new_length_sq > 0.0) {
      const double scale = std::sqrt(old_length_sq / new_length_sq);
      sx *= scale, sy *= scale, sz *= scale;
    }
  }
  sx += (vx - normal_speed * nx) * dt;
  sy += (vy - normal_speed * ny) * dt;
  sz += (vz - normal_speed * nz) * dt;

  double tx = -c.tangential_stiffness * sx, ty = -c.tangential_stiffness * sy,
         tz = -c.tangential_stiffness * sz;
  const double limit = c.friction * std::max(normal_magnitude, 0.0);
  const double tangential_sq = tx * tx + ty * ty + tz * tz;
  if (tangential_sq > limit * limit) {
    // Sliding: cap the force and make the spring consistent with it.
    const double scale = limit / std::sqrt(tangential_sq);
    tx *= scale, ty *= scale, tz *= scale;
    const double inv_k = c.tangential_stiffness > 0.0 ? -1.0 / c.tangential_stiffness : 0.0;
    sx = tx * inv_k, sy = ty * inv_k, sz = tz * inv_k;
  }
  spring[0] = sx, spring[1] = sy, spring[2] = sz;
  force[0] = normal_magnitude * nx + tx;
  force[1] = normal_magnitude * ny + ty;
  force[2] = normal_magnitude * nz + tz;
}

}  // namespace polydem
