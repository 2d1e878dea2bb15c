// Hertz-Mindlin: the non-linear law LIGGGHTS (`pair_style gran model hertz tangential history`, its
// defaults), EDEM and Yade users expect, as a second contact law beside the paper's linear one
// (contact_law.hpp for the interface). Selected per contact model by ContactModel::law.
//
// Both bodies are of the model's material (Young's modulus E, Poisson ratio nu), so
//   E* = E / (2 (1 - nu^2)),   G* = E / (4 (2 - nu) (1 + nu)),
// and with the point's effective radius R* (r_a r_b / (r_a + r_b) for two spheres, r for a sphere on a
// wall; the kernels say what they pass for other shapes) and the table's reduced mass m* (m for walls):
//   S_n = 2 E* sqrt(R* delta),  k_n = 4/3 E* sqrt(R* delta),  S_t = k_t = 8 G* sqrt(R* delta),
//   gamma_n = -2 sqrt(5/6) beta sqrt(S_n m*),  gamma_t = -2 sqrt(5/6) beta sqrt(S_t m*),
//   beta = ln e / sqrt(ln^2 e + pi^2),
//   F_n = k_n delta - gamma_n v_n                (not clipped at zero, as LIGGGHTS without limitForce)
//   F_t = -k_t s - gamma_t v_t, and when |k_t s| > mu F_n: F_t = -mu F_n s / |s|, s reset to -F_t / k_t
// with s the tangential displacement, advanced and rotated into the tangent plane as in the linear law.
// The damping is Tsuji-style (Tsuji, Tanaka & Ishida 1992): gamma grows as delta^(1/4), which makes the
// restitution independent of the impact speed; with LIGGGHTS' factor 2 sqrt(5/6) beta the restitution
// of the normal equation of motion is e itself (to 1e-6 for e = 0.1-0.9, integrated in
// tests/solver/hertz_test.cpp, which also measures the solver's impacts against it). The
// tangential stiffness uses the current overlap with the stored displacement, as LIGGGHTS does, rather
// than Mindlin's incremental loading history. Differences from LIGGGHTS' implementation: the spring is
// rotated keeping its length (LIGGGHTS projects it), and the Coulomb cap is mu max(F_n, 0) (LIGGGHTS: mu
// |F_n|), as in our linear law; both matter only for a contact that is ending.
#pragma once

#include <algorithm>
#include <cmath>

#include "polydem/contact_law.hpp"

namespace polydem {

struct HertzMindlin {
  // The impact speed at which contact_duration evaluates the Hertz duration for the time-step check: the
  // contact shortens as v^(-1/5), and bodies in a 1 m hopper reach about 4.4 m/s in free fall.
  static constexpr double kReferenceSpeed = 5.0;  // m/s

  struct Coefficients {
    double effective_modulus = 0.0;  // E*, Pa
    double effective_shear = 0.0;    // G*, Pa
    double damping_factor = 0.0;     // -2 sqrt(5/6) beta sqrt(m*), kg^(1/2) (>= 0)
    double friction = 0.0;           // mu
  };

  static double log_restitution_factor(double restitution) {
    const double log_e = std::log(restitution);
    return log_e / std::sqrt(log_e * log_e + kPi * kPi);  // beta <= 0
  }

  static Coefficients coefficients(const ContactModel& m, double reduced_mass) {
    const double nu = m.poisson_ratio, e = m.youngs_modulus;
    Coefficients c;
    c.effective_modulus = e / (2.0 * (1.0 - nu * nu));
    c.effective_shear = e / (4.0 * (2.0 - nu) * (1.0 + nu));
    c.damping_factor =
        -2.0 * std::sqrt(5.0 / 6.0) * log_restitution_factor(m.restitution) * std::sqrt(reduced_mass);
    c.friction = m.friction;
    return c;
  }

  // Undamped Hertz duration 2.9432 delta_max / v with delta_max = (15 m* v^2 / (16 E* sqrt(R*)))^(2/5)
  // (Johnson, Contact Mechanics, 1985, 11.1), at kReferenceSpeed; damping lengthens the contact.
  static double contact_duration(const ContactModel& m, double reduced_mass, double radius) {
    const double v = kReferenceSpeed;
    const double e_star = m.youngs_modulus / (2.0 * (1.0 - m.poisson_ratio * m.poisson_ratio));
    const double delta_max = std::pow(15.0 * reduced_mass * v * v / (16.0 * e_star * std::sqrt(radius)), 0.4);
    return 2.9432 * delta_max / v;
  }

  static void force(const Coefficients& c, const ContactKinematics& k, double* spring, double dt,
                    double* force) {
    const double* n = k.normal;
    const double* v = k.relative_velocity;
    const double root = std::sqrt(k.radius * std::max(k.overlap, 0.0));  // sqrt(R* delta), m
    const double normal_stiffness = 4.0 / 3.0 * c.effective_modulus * root;
    const double tangential_stiffness = 8.0 * c.effective_shear * root;
    const double normal_damping = c.damping_factor * std::sqrt(2.0 * c.effective_modulus * root);
    const double tangential_damping = c.damping_factor * std::sqrt(tangential_stiffness);
    const double normal_speed = v[0] * n[0] + v[1] * n[1] + v[2] * n[2];
    const double normal_magnitude = normal_stiffness * k.overlap - normal_damping * normal_speed;

    double sx = spring[0], sy = spring[1], sz = spring[2];
    advance_spring(n, v, normal_speed, dt, sx, sy, sz);
    double tx = -tangential_stiffness * sx, ty = -tangential_stiffness * sy, tz = -tangential_stiffness * sz;
    const double limit = c.friction * std::max(normal_magnitude, 0.0);
    const double elastic_sq = tx * tx + ty * ty + tz * tz;
    if (elastic_sq > limit * limit) {
      // Sliding: the elastic force capped, no tangential damping, the spring consistent with the cap.
      const double scale = limit / std::sqrt(elastic_sq);
      tx *= scale, ty *= scale, tz *= scale;
      const double inv_k = tangential_stiffness > 0.0 ? -1.0 / tangential_stiffness : 0.0;
      sx = tx * inv_k, sy = ty * inv_k, sz = tz * inv_k;
    } else {
      tx -= tangential_damping * (v[0] - normal_speed * n[0]);
      ty -= tangential_damping * (v[1] - normal_speed * n[1]);
      tz -= tangential_damping * (v[2] - normal_speed * n[2]);
    }
    spring[0] = sx, spring[1] = sy, spring[2] = sz;
    force[0] = normal_magnitude * n[0] + tx;
    force[1] = normal_magnitude * n[1] + ty;
    force[2] = normal_magnitude * n[2] + tz;
  }
};

}  // namespace polydem
