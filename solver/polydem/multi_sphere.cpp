#include "polydem/multi_sphere.hpp"

#include <algorithm>
#include <atomic>

#include "polydem/contact_assembler.hpp"
#include "polydem/sphere_contact.hpp"

namespace polydem {

namespace {

// A body's contact spheres as seen by the kernel.
struct BodyElements {
  const ShapeTemplate* shape;
  const Vec3* centers;  // world positions, `count` of them
  Vec3 position, velocity, omega;
  std::size_t count;
};

BodyElements elements_of(const World& w, const std::vector<ShapeTemplate>& templates, std::uint32_t i) {
  const ShapeTemplate& t = templates[w.template_index[i]];
  const bool cluster = w.kind[i] == ShapeKind::kCluster;
  return {&t,
          cluster ? &w.element_position[w.element_begin[i]] : &w.position[i],
          w.position[i],
          w.velocity[i],
          w.angular_velocity[i],
          t.sphere_radii.size()};
}

// Lever of contact sphere k from its body's centre of mass to the contact, given the lever from the
// sphere's centre: a sphere at the centre of mass adds nothing (not even a zero), so a single-sphere
// cluster matches a sphere bit for bit.
Vec3 body_lever(const BodyElements& e, std::size_t k, const Vec3& from_sphere) {
  return e.shape->sphere_centers[k].isZero(0.0) ? from_sphere : Vec3(e.centers[k] - e.position + from_sphere);
}

struct ClusterPair {
  template <class Law>
  static void collide(World& w, const StepContext& ctx, KernelOutput& out) {
    PairList<PointSprings>& pairs = w.contacts.cluster;
    if (pairs.size() == 0) return;
    const std::vector<ShapeTemplate>& templates = ctx.scene.templates;
    const ContactTable<Law>& table = ctx.tables.get<Law>();
    const GroupRule rule =
        ctx.scene.multi_contact == MultiContact::kMean ? GroupRule::kMean : GroupRule::kSum;
    const double max_fraction = out.guard.max_fraction();
    const std::uint32_t* offset = ctx.lists.cluster_offset.data();
    const std::uint32_t* element_pairs = ctx.lists.cluster_element_pairs.data();
    const float* element_gap = ctx.lists.cluster_element_gap.data();
    const double* moved = ctx.lists.moved.data();
    std::atomic<std::int64_t> candidates{0}, tests{0}, touching{0}, point_count{0};
    ctx.parallel.parallel_for(pairs.size(), 64, [&](std::size_t begin, std::size_t end) {
      thread_local PointSprings fresh_of_thread;
      thread_local std::vector<std::uint32_t> open_of_thread;
      PointSprings& fresh = fresh_of_thread;
      std::vector<std::uint32_t>& open = open_of_thread;
      std::int64_t range_candidates = 0, range_tests = 0, range_touching = 0, range_points = 0;
      for (std::size_t p = begin; p < end; ++p) {
        const std::uint32_t a = pairs.a[p], b = pairs.b[p];
        if (w.asleep[a] & w.asleep[b]) {  // two sleeping bodies: not evaluated, the springs kept
          write_apart(out.slots, p);
          continue;
        }
        // Bounding spheres first: most candidate pairs do not touch.
        const double reach = w.radius[a] + w.radius[b];
        if ((w.position[b] - w.position[a]).squaredNorm() >= reach * reach) {
          pairs.history[p].clear();
          write_apart(out.slots, p);
          continue;
        }
        ++range_candidates;
        const BodyElements ea = elements_of(w, templates, a);
        const BodyElements eb = elements_of(w, templates, b);
        const double* radii_a = ea.shape->sphere_radii.data();
        const double* radii_b = eb.shape->sphere_radii.data();
        // Last step's springs were stored in the order the points are visited here (increasing key), so
        // one forward cursor finds them; the new ones collect in the scratch list, swapped in at the end.
        PointSprings& history = pairs.history[p];
        fresh.clear();
        const OrderedSprings springs{history.data(), history.data() + history.size(), &fresh};
        ContactAssembler<Law> contact(table.between(w.template_index[a], w.template_index[b]), ctx.dt);
        contact.begin_group(rule);
        // Only the sub-sphere pairs the broad phase found within reach, and of those only the ones whose
        // gap at the rebuild the two bodies' motion since may have closed: the list is by increasing gap,
        // so they are its prefix up to the first gap beyond that. They are tested exactly in increasing
        // key ka << 16 | kb (insertion sort: a handful each), the order the springs are stored in.
        const float closed = static_cast<float>((moved[a] + moved[b]) * (1.0 + 1e-6)) * (1.0f + 1e-6f);
        const std::uint32_t first = offset[p], count = offset[p + 1] - first;
        if (open.size() < count) open.resize(count);
        std::uint32_t open_count = 0;
        for (; open_count < count && element_gap[first + open_count] <= closed; ++open_count) {
          const std::uint32_t e = first + open_count, key = element_pairs[e];
          std::uint32_t at = open_count;
          for (; at > 0 && element_pairs[open[at - 1]] > key; --at) open[at] = open[at - 1];
          open[at] = e;
        }
        range_tests += open_count;
        for (std::uint32_t o = 0; o < open_count; ++o) {
          const std::uint32_t e = open[o];
          const std::uint32_t ka = element_pairs[e] >> 16, kb = element_pairs[e] & 0xffffu;
          const double ra = radii_a[ka], rb = radii_b[kb];
          ForcePoint point;
          if (!sphere_touch(ea.centers[ka], ra, eb.centers[kb], rb, point)) continue;
          if (point.overlap > max_fraction * std::min(ra, rb)) out.guard.report(p);
          // Moments about the master bodies' centres of mass (eq. 4).
          point.lever_a = body_lever(ea, ka, point.lever_a);
          point.lever_b = body_lever(eb, kb, point.lever_b);
          point.relative_velocity =
              relative_velocity(ea.velocity, ea.omega, point.lever_a, eb.velocity, eb.omega, point.lever_b);
          point.key = element_pairs[e];
          contact.add(point, springs);
        }
        contact.end_group();
        range_touching += contact.points() > 0 ? 1 : 0;
        range_points += contact.points();
        history.swap(fresh);
        contact.write_pair(out.slots, p);
      }
      candidates += range_candidates, tests += range_tests, touching += range_touching,
          point_count += range_points;
    });
    out.work.candidates += candidates, out.work.plane_queries += tests, out.work.touching += touching,
        out.work.contact_points += point_count;
  }
};

}  // namespace

LawKernels cluster_pair_kernels() {
  return law_kernels<ClusterPair>();
}

}  // namespace polydem
