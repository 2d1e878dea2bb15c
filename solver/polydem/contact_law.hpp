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
inline Vec3 contact_force(const ContactCoefficients& c, const Vec3& normal, double overlap,
                          const Vec3& relative_velocity, Vec3& spring, double dt) {
  const double normal_speed = relative_velocity.dot(normal);
  const double normal_magnitude = c.normal_stiffness * overlap - c.normal_damping * normal_speed;

  // Rotate the stored spring into the current tangent plane, keeping its length.
  const double old_length_sq = spring.squaredNorm();
  if (old_length_sq > 0.0) {
    spring -= spring.dot(normal) * normal;
    const double new_length_sq = spring.squaredNorm();
    if (new_length_sq > 0.0) spring *= std::sqrt(old_length_sq / new_length_sq);
  }
  const Vec3 tangential_velocity = relative_velocity - normal_speed * normal;
  spring += tangential_velocity * dt;

  Vec3 tangential = -c.tangential_stiffness * spring;
  const double limit = c.friction * std::max(normal_magnitude, 0.0);
  const double tangential_sq = tangential.squaredNorm();
  if (tangential_sq > limit * limit) {
    // Sliding: cap the force and make the spring consistent with it.
    tangential *= limit / std::sqrt(tangential_sq);
    spring = c.tangential_stiffness > 0.0 ? Vec3(-tangential / c.tangential_stiffness) : Vec3::Zero();
  }
  return normal_magnitude * normal + tangential;
}

}  // namespace polydem
