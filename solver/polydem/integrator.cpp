#include "polydem/integrator.hpp"

#include <atomic>
#include <cmath>
#include <limits>

namespace polydem {

void kick_drift(World& world, double dt, const Parallelism& parallel) {
  const double half = 0.5 * dt;
  parallel.parallel_for(world.body_count(), 512, [&](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) {
      world.velocity[i] += world.force[i] * (world.inv_mass[i] * half);
      world.angular_velocity[i] += world.torque[i] * (world.inv_inertia[i] * half);
      world.position[i] += world.velocity[i] * dt;
    }
  });
}

Runaway kick(World& world, double dt, double max_speed, const Parallelism& parallel) {
  const double half = 0.5 * dt;
  const double max_speed_sq = max_speed * max_speed;
  std::atomic<std::size_t> first{std::numeric_limits<std::size_t>::max()};
  parallel.parallel_for(world.body_count(), 512, [&](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) {
      world.velocity[i] += world.force[i] * (world.inv_mass[i] * half);
      world.angular_velocity[i] += world.torque[i] * (world.inv_inertia[i] * half);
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
