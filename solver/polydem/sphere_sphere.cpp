#include "polydem/sphere_sphere.hpp"

#include <algorithm>

#include "polydem/contact_assembler.hpp"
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
  const std::uint8_t* asleep;
  Vec3* spring;
  BodyContribution* slots;
  const ContactTable<Law>* table;
  OverlapGuard* guard;
  double max_fraction;
  double dt;
};

template <class Law>
void evaluate_pairs(const PairKernel<Law> k, std::size_t begin, std::size_t end) {
  for (std::size_t p = begin; p < end; ++p) {
    const std::uint32_t a = k.a[p], b = k.b[p];
    if (k.asleep[a] & k.asleep[b]) {  // two sleeping bodies: not evaluated, the spring kept
      write_apart(k.slots, p);
      continue;
    }
    const double ra = k.radius[a], rb = k.radius[b];
    ForcePoint point;
    if (!sphere_touch(k.position[a], ra, k.position[b], rb, point)) {
      k.spring[p].setZero();
      write_apart(k.slots, p);
      continue;
    }
    if (point.overlap > k.max_fraction * std::min(ra, rb)) k.guard->report(p);
    point.relative_velocity =
        relative_velocity(k.velocity[a], k.omega[a], point.lever_a, k.velocity[b], k.omega[b], point.lever_b);
    ContactAssembler<Law> contact(k.table->between(k.templ[a], k.templ[b]), k.dt);
    contact.begin_group(GroupRule::kSum);
    contact.add(point, OneSpring{&k.spring[p]});
    contact.end_group();
    contact.write_pair(k.slots, p);
  }
}

struct SphereSphere {
  template <class Law>
  static void collide(World& world, const StepContext& ctx, KernelOutput& out) {
    PairList<Vec3>& pairs = world.contacts.sphere_sphere;
    const PairKernel<Law> kernel{pairs.a.data(),
                                 pairs.b.data(),
                                 world.position.data(),
                                 world.velocity.data(),
                                 world.angular_velocity.data(),
                                 world.radius.data(),
                                 world.template_index.data(),
                                 world.asleep.data(),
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
