// Contact laws: the force at one contact point as a pure function of its geometry, its kinematics and
// its tangential spring. Every pair kind feeds the same law through the assembler (contact_assembler.hpp),
// so the physics is written once and serves pairs and walls alike (as a LAMMPS granular normal model is
// one class and one row of its register table).
//
// A law is a type L with
//   struct L::Coefficients                     what a pair of templates (or a template and the walls)
//                                              needs, precomputed once per scene (contact_table.hpp);
//   static Coefficients L::coefficients(const ContactModel&, double reduced_mass);
//   static double L::contact_duration(const ContactModel&, double reduced_mass, double radius);
//                                              s, the shortest contact the time step must resolve;
//   static void L::force(const Coefficients&, const ContactKinematics&, double* spring, double dt,
//                        double* force);       N, on body B; the spring (m) is updated.
// and one entry in ContactLaws (contact_laws.hpp), at the position of its ContactLaw value (scene.hpp).
// The kernels are instantiated for every law in the list and the solver picks one per contact model, once
// per step, outside every loop, so a law costs no call per contact point. The laws: LinearSpringDashpot
// below, HertzMindlin (hertz_mindlin.hpp).
//
// The paper's law (Hoehner et al. 2012, 2.1), LinearSpringDashpot:
// Normal: linear spring-dashpot, F_n = k_n delta - c_n v_n, with c_n from the restitution coefficient
// for the pair's reduced mass, c_n = -2 ln(e) sqrt(m k_n) / sqrt(pi^2 + ln^2 e). The force is not
// clipped at zero: the closed-form relation between e and c_n assumes it is not, and it is what
// LIGGGHTS' hooke model does too.
// Tangential: Cundall & Strack (1979) incremental spring, rotated into the current tangent plane each
// step, capped by Coulomb friction mu max(F_n, 0) with the spring reset to the sliding value. No tangential
// dashpot (Hoehner et al. 2012, 2.1).
#pragma once

#include <algorithm>
#include <cmath>

#include "polydem/scene.hpp"
#include "polydem/types.hpp"

namespace polydem {

// What a law reads of one contact point.
struct ContactKinematics {
  const double* normal;             // unit, from body A to body B
  double overlap;                   // m, > 0 when touching
  const double* relative_velocity;  // m/s, of B's material minus A's at the point
  double radius;                    // m, effective radius of curvature R* (laws that need it)
};

// Rotates the stored spring into the current tangent plane, keeping its length, then adds the tangential
// displacement of this step. `normal_speed` is v . n.
inline void advance_spring(const double* n, const double* v, double normal_speed, double dt, double& sx,
                           double& sy, double& sz) {
  const double old_length_sq = sx * sx + sy * sy + sz * sz;
  if (old_length_sq > 0.0) {
    const double sn = sx * n[0] + sy * n[1] + sz * n[2];
    sx -= sn * n[0], sy -= sn * n[1], sz -= sn * n[2];
    const double new_length_sq = sx * sx + sy * sy + sz * sz;
    if (new_length_sq > 0.0) {
      const double scale = std::sqrt(old_length_sq / new_length_sq);
      sx *= scale, sy *= scale, sz *= scale;
    }
  }
  sx += (v[0] - normal_speed * n[0]) * dt;
  sy += (v[1] - normal_speed * n[1]) * dt;
  sz += (v[2] - normal_speed * n[2]) * dt;
}

struct LinearSpringDashpot {
  struct Coefficients {
    double normal_stiffness = 0.0;      // k_n, N/m
    double normal_damping = 0.0;        // c_n, N s/m
    double tangential_stiffness = 0.0;  // k_t, N/m
    double friction = 0.0;              // mu
  };

  static Coefficients coefficients(const ContactModel& m, double reduced_mass) {
    return {m.normal_stiffness, normal_damping(m, reduced_mass), m.tangential_stiffness, m.friction};
  }
  static double contact_duration(const ContactModel& m, double reduced_mass, double) {
    return polydem::contact_duration(m, reduced_mass);
  }

  // Written component by component: with Eigen's 3-vectors GCC mixes two-lane and scalar operations and
  // stalls on store-to-load forwarding, which cost a fifth of the sphere-sphere kernel (measured with perf).
  static void force(const Coefficients& c, const ContactKinematics& k, double* spring, double dt,
                    double* force) {
    const double* n = k.normal;
    const double* v = k.relative_velocity;
    const double normal_speed = v[0] * n[0] + v[1] * n[1] + v[2] * n[2];
    const double normal_magnitude = c.normal_stiffness * k.overlap - c.normal_damping * normal_speed;
    double sx = spring[0], sy = spring[1], sz = spring[2];
    advance_spring(n, v, normal_speed, dt, sx, sy, sz);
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
    force[0] = normal_magnitude * n[0] + tx;
    force[1] = normal_magnitude * n[1] + ty;
    force[2] = normal_magnitude * n[2] + tz;
  }
};

}  // namespace polydem
