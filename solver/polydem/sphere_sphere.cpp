#include "polydem/sphere_sphere.hpp"

#include <cmath>

#include "polydem/sphere_contact.hpp"

namespace polydem {

namespace {

// Everything the kernel reads and writes, passed by value so the loop keeps the pointers in registers
// (captured by reference, they were reloaded after every store).
template <class Law>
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
  const ContactTable<Law>* table;
  OverlapGuard* guard;
  double max_fraction;
  double dt;
};

template <class Law>
void evaluate_pairs(const PairKernel<Law> k, std::size_t begin, std::size_t end) {
  for (std::size_t p = begin; p < end; ++p) {
    const std::uint32_t a = k.a[p], b = k.b[p];
    BodyContribution& on_a = k.contribution[2 * p];
    BodyContribution& on_b = k.contribution[2 * p + 1];
    const SphereState sa{k.position[a].data(), k.velocity[a].data(), k.omega[a].data(), k.radius[a]};
    const SphereState sb{k.position[b].data(), k.velocity[b].data(), k.omega[b].data(), k.radius[b]};
    SphereContactForce c;
    if (!sphere_contact<Law>(sa, sb, k.table->between(k.templ[a], k.templ[b]), k.spring[p].data(), k.dt, c)) {
      k.spring[p].setZero();
      on_a.force.setZero();
      on_a.torque.setZero();
      on_b.force.setZero();
      on_b.torque.setZero();
      continue;
    }
    if (c.overlap > k.max_fraction * std::min(sa.radius, sb.radius)) k.guard->report(p);
    on_a.force = Vec3(-c.force[0], -c.force[1], -c.force[2]);
    on_a.torque = Vec3(c.torque_a[0], c.torque_a[1], c.torque_a[2]);
    on_b.force = Vec3(c.force[0], c.force[1], c.force[2]);
    on_b.torque = Vec3(c.torque_b[0], c.torque_b[1], c.torque_b[2]);
  }
}

struct SphereSphere {
  template <class Law>
  static void collide(World& world, const StepContext& ctx, KernelOutput& out) {
    PairList<Vec3>& pairs = world.contacts.sphere_sphere;
    // Scalar code on purpose, see contact_law.hpp.
    const PairKernel<Law> kernel{pairs.a.data(),
                                 pairs.b.data(),
                                 world.position.data(),
                                 world.velocity.data(),
                                 world.angular_velocity.data(),
                                 world.radius.data(),
                                 world.template_index.data(),
                                 pairs.history.data(),
                                 out.slots,
                                 &ctx.tables.get<Law>(),
                                 &out.guard,
                                 out.guard.max_fraction(),
                                 ctx.dt};
    ctx.parallel.parallel_for(pairs.size(), 512, [kernel](std::size_t begin, std::size_t end) {
      evaluate_pairs(kernel, begin, end);
    });
  }
};

}  // namespace

LawKernels sphere_sphere_kernels() {
  return law_kernels<SphereSphere>();
}

}  // namespace polydem
