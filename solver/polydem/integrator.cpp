#include "polydem/integrator.hpp"

#include <atomic>
#include <cmath>
#include <limits>

namespace polydem {

Vec3 angular_velocity_of(const Quat& orientation, const Vec3& angular_momentum, const Vec3& inv_inertia) {
  const Mat3 r = orientation.toRotationMatrix();
  return r * (inv_inertia.cwiseProduct(r.transpose() * angular_momentum));
}

void rotate_free(Quat& orientation, const Vec3& angular_momentum, const Vec3& inv_inertia, double dt) {
  Vec3 pi = orientation.conjugate() * angular_momentum;  // body-frame angular momentum
  auto about = [&](int k, double h) {
    // The body turns about its axis k; seen from the body, L turns the other way. The turn is the
    // Cayley form of exp(h w_k): an exact rotation, by 2 atan(h w_k / 2) instead of h w_k (an O(h^3)
    // difference), so |L| and the energy stay exact while no sine or cosine is evaluated.
    const double t = 0.5 * h * pi[k] * inv_inertia[k];  // tan of half the turn
    const double inv = 1.0 / (1.0 + t * t);
    const double c = (1.0 - t * t) * inv, s = 2.0 * t * inv;
    const int i = (k + 1) % 3, j = (k + 2) % 3;
    const double pi_i = pi[i], pi_j = pi[j];
    pi[i] = c * pi_i + s * pi_j;
    pi[j] = -s * pi_i + c * pi_j;
    // orientation * (1, t e_k), written out: half the multiplications of a general product.
    // Normalised once at the end.
    const double w = orientation.w(), x = orientation.x(), y = orientation.y(), z = orientation.z();
    if (k == 0) {
      orientation = Quat(w - t * x, x + t * w, y + t * z, z - t * y);
    } else if (k == 1) {
      orientation = Quat(w - t * y, x - t * z, y + t * w, z + t * x);
    } else {
      orientation = Quat(w - t * z, x + t * y, y - t * x, z + t * w);
    }
  };
  const double half = 0.5 * dt;
  about(0, half);
  about(1, half);
  about(2, dt);
  about(1, half);
  about(0, half);
  orientation.normalize();
}

namespace {

// The rotational half kick of body i: w directly for rotation-free bodies, L (and w from it) otherwise.
void kick_rotation(World& world, std::size_t i, double half) {
  if (!world.rotates[i]) {
    world.angular_velocity[i] += world.torque[i] * (world.inv_inertia[i].x() * half);
    return;
  }
  world.angular_momentum[i] += world.torque[i] * half;
  world.angular_velocity[i] =
      angular_velocity_of(world.orientation[i], world.angular_momentum[i], world.inv_inertia[i]);
}

}  // namespace

void kick_drift(World& world, double dt, const Parallelism& parallel) {
  const double half = 0.5 * dt;
  parallel.parallel_for(world.body_count(), 512, [&world, dt, half](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) {
      if (world.asleep[i]) continue;
      world.velocity[i] += world.force[i] * (world.inv_mass[i] * half);
      world.position[i] += world.velocity[i] * dt;
      if (!world.rotates[i]) {
        kick_rotation(world, i, half);
        continue;
      }
      world.angular_momentum[i] += world.torque[i] * half;
      rotate_free(world.orientation[i], world.angular_momentum[i], world.inv_inertia[i], dt);
      world.angular_velocity[i] =
          angular_velocity_of(world.orientation[i], world.angular_momentum[i], world.inv_inertia[i]);
    }
  });
}

Runaway kick(World& world, double dt, double max_speed, const Parallelism& parallel) {
  const double half = 0.5 * dt;
  const double max_speed_sq = max_speed * max_speed;
  std::atomic<std::size_t> first{std::numeric_limits<std::size_t>::max()};
  parallel.parallel_for(world.body_count(), 512, [&, half](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) {
      if (world.asleep[i]) continue;
      world.velocity[i] += world.force[i] * (world.inv_mass[i] * half);
      kick_rotation(world, i, half);
      const double speed_sq = world.velocity[i].squaredNorm();
      // Written so that NaN fails the test too.
      if (!(speed_sq <= max_speed_sq) || !world.position[i].allFinite() ||
          !world.angular_velocity[i].allFinite()) {
        std::size_t seen = first.load(std::memory_order_relaxed);
        while (i < seen && !first.compare_exchange_weak(seen, i, std::memory_order_relaxed)) {
        }
      }
    }
  });
  Runaway r;
  const std::size_t i = first.load();
  if (i != std::numeric_limits<std::size_t>::max()) {
    r.found = true;
    r.body = i;
    r.speed = world.velocity[i].norm();
  }
  return r;
}

}  // namespace polydem
