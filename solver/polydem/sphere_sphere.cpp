#include "polydem/sphere_sphere.hpp"

#include <cmath>

#include "polydem/contact_law.hpp"

namespace polydem {

namespace {

// Everything the kernel reads and writes, passed by value so the loop keeps the pointers in registers
// (captured by reference, they were reloaded after every store).
struct PairKernel {
  const std::uint32_t* a;
  const std::uint32_t* b;
  const Vec3* position;
  const Vec3* velocity;
  const Vec3* omega;
  const double* radius;
  const int* templ;
  Vec3* spring;
  BodyContribution* contribution;
  const ContactTable* table;
  OverlapGuard* guard;
  double max_fraction;
  double dt;
};

void evaluate_pairs(const PairKernel k, std::size_t begin, std::size_t end) {
  for (std::size_t p = begin; p < end; ++p) {
    const std::uint32_t a = k.a[p], b = k.b[p];
    const double dx = k.position[b].x() - k.position[a].x();
    const double dy = k.position[b].y() - k.position[a].y();
    const double dz = k.position[b].z() - k.position[a].z();
    const double ra = k.radius[a], rb = k.radius[b];
    const double reach = ra + rb;
    const double dist_sq = dx * dx + dy * dy + dz * dz;
    BodyContribution& on_a = k.contribution[2 * p];
    BodyContribution& on_b = k.contribution[2 * p + 1];
    if (dist_sq >= reach * reach) {
      k.spring[p].setZero();
      on_a.force.setZero();
      on_a.torque.setZero();
      on_b.force.setZero();
      on_b.torque.setZero();
      continue;
    }
    const double dist = std::sqrt(dist_sq);
    const double inv = dist > 0.0 ? 1.0 / dist : 0.0;
    const double n[3] = {dx * inv, dy * inv, dist > 0.0 ? dz * inv : 1.0};
    const double overlap = reach - dist;
    if (overlap > k.max_fraction * std::min(ra, rb)) k.guard->report(p);
    // Material velocity of each sphere at the contact point: v + w x (+-r n).
    const Vec3& wa = k.omega[a];
    const Vec3& wb = k.omega[b];
    const Vec3& va = k.velocity[a];
    const Vec3& vb = k.velocity[b];
    const double rel[3] = {
        vb.x() - va.x() - rb * (wb.y() * n[2] - wb.z() * n[1]) - ra * (wa.y() * n[2] - wa.z() * n[1]),
        vb.y() - va.y() - rb * (wb.z() * n[0] - wb.x() * n[2]) - ra * (wa.z() * n[0] - wa.x() * n[2]),
        vb.z() - va.z() - rb * (wb.x() * n[1] - wb.y() * n[0]) - ra * (wa.x() * n[1] - wa.y() * n[0])};
    double f[3];
    contact_force(k.table->between(k.templ[a], k.templ[b]), n, overlap, rel, k.spring[p].data(), k.dt, f);
    // Force on a is -f; torques (r_a n) x (-f) and (-r_b n) x f.
    const double cx = n[1] * f[2] - n[2] * f[1], cy = n[2] * f[0] - n[0] * f[2],
                 cz = n[0] * f[1] - n[1] * f[0];
    on_a.force = Vec3(-f[0], -f[1], -f[2]);
    on_a.torque = Vec3(-ra * cx, -ra * cy, -ra * cz);
    on_b.force = Vec3(f[0], f[1], f[2]);
    on_b.torque = Vec3(-rb * cx, -rb * cy, -rb * cz);
  }
}

}  // namespace

void collide_sphere_sphere(World& world, const ContactTable& table, double dt, const Parallelism& parallel,
                           std::vector<BodyContribution>& out, OverlapGuard& guard) {
  SpherePairs& pairs = world.sphere_pairs;
  out.resize(2 * pairs.size());
  // Scalar code on purpose, see contact_law.hpp.
  const PairKernel kernel{pairs.a.data(),
                          pairs.b.data(),
                          world.position.data(),
                          world.velocity.data(),
                          world.angular_velocity.data(),
                          world.radius.data(),
                          world.template_index.data(),
                          pairs.spring.data(),
                          out.data(),
                          &table,
                          &guard,
                          guard.max_fraction(),
                          dt};
  parallel.parallel_for(pairs.size(), 512,
                        [kernel](std::size_t begin, std::size_t end) { evaluate_pairs(kernel, begin, end); });
}

}  // namespace polydem
