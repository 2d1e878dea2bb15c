#include "polydem/sphere_sphere.hpp"

#include <cmath>

#include "polydem/contact_law.hpp"

namespace polydem {

void collide_sphere_sphere(World& world, const ContactTable& table, double dt, const Parallelism& parallel,
                           std::vector<PairContribution>& out, OverlapGuard& guard) {
  SpherePairs& pairs = world.sphere_pairs;
  out.resize(pairs.size());
  const double max_fraction = guard.max_fraction();
  parallel.parallel_for(pairs.size(), 256, [&](std::size_t p) {
    const std::uint32_t a = pairs.a[p], b = pairs.b[p];
    const Vec3 d = world.position[b] - world.position[a];
    const double ra = world.radius[a], rb = world.radius[b];
    const double reach = ra + rb;
    const double dist_sq = d.squaredNorm();
    PairContribution& c = out[p];
    if (dist_sq >= reach * reach) {
      pairs.spring[p].setZero();
      c.force_on_a.setZero();
      c.torque_on_a.setZero();
      c.torque_on_b.setZero();
      return;
    }
    const double dist = std::sqrt(dist_sq);
    const Vec3 n = dist > 0.0 ? Vec3(d / dist) : Vec3::UnitZ();
    const double overlap = reach - dist;
    if (overlap > max_fraction * std::min(ra, rb)) guard.report(p);
    // Material velocities at the contact point, taken on each sphere's surface along the normal.
    const Vec3 va = world.velocity[a] + world.angular_velocity[a].cross(ra * n);
    const Vec3 vb = world.velocity[b] + world.angular_velocity[b].cross(-rb * n);
    const Vec3 f_on_b = contact_force(table.between(world.template_index[a], world.template_index[b]), n,
                                      overlap, vb - va, pairs.spring[p], dt);
    c.force_on_a = -f_on_b;
    c.torque_on_a = (ra * n).cross(c.force_on_a);
    c.torque_on_b = (-rb * n).cross(f_on_b);
  });
}

}  // namespace polydem
