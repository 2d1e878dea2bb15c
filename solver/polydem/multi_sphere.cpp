#include "polydem/multi_sphere.hpp"

#include <algorithm>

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

// Indices of the contact spheres of `e` that reach into the bounding sphere of the other body.
void prune(const BodyElements& e, const Vec3& other_center, double other_radius,
           std::vector<std::uint16_t>& out) {
  out.clear();
  for (std::size_t k = 0; k < e.count; ++k) {
    const double reach = e.shape->sphere_radii[k] + other_radius;
    if ((e.centers[k] - other_center).squaredNorm() < reach * reach)
      out.push_back(static_cast<std::uint16_t>(k));
  }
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
    const std::vector<ShapeTemplate>& templates = ctx.scene.templates;
    const ContactTable<Law>& table = ctx.tables.get<Law>();
    const GroupRule rule =
        ctx.scene.multi_contact == MultiContact::kMean ? GroupRule::kMean : GroupRule::kSum;
    const double max_fraction = out.guard.max_fraction();
    ctx.parallel.parallel_for(pairs.size(), 64, [&](std::size_t begin, std::size_t end) {
      thread_local std::vector<std::uint16_t> cand_a, cand_b;
      thread_local PointSprings fresh;
      for (std::size_t p = begin; p < end; ++p) {
        const std::uint32_t a = pairs.a[p], b = pairs.b[p];
        // Bounding spheres first: most candidate pairs do not touch.
        const double reach = w.radius[a] + w.radius[b];
        if ((w.position[b] - w.position[a]).squaredNorm() >= reach * reach) {
          pairs.history[p].clear();
          write_apart(out.slots, p);
          continue;
        }
        const BodyElements ea = elements_of(w, templates, a);
        const BodyElements eb = elements_of(w, templates, b);
        prune(ea, eb.position, w.radius[b], cand_a);
        prune(eb, ea.position, w.radius[a], cand_b);
        // The previous springs are read from the pair's list; the new ones collect in a scratch list that
        // replaces it at the end (assign keeps the capacity).
        const PointSprings& old = pairs.history[p];
        fresh.clear();
        const KeyedSprings springs{old.data(), old.size(), &fresh};
        ContactAssembler<Law> contact(table.between(w.template_index[a], w.template_index[b]), ctx.dt);
        contact.begin_group(rule);
        for (const std::uint16_t ka : cand_a) {
          const double ra = ea.shape->sphere_radii[ka];
          for (const std::uint16_t kb : cand_b) {
            const double rb = eb.shape->sphere_radii[kb];
            ForcePoint point;
            if (!sphere_touch(ea.centers[ka], ra, eb.centers[kb], rb, point)) continue;
            if (point.overlap > max_fraction * std::min(ra, rb)) out.guard.report(p);
            // Moments about the master bodies' centres of mass (eq. 4).
            point.lever_a = body_lever(ea, ka, point.lever_a);
            point.lever_b = body_lever(eb, kb, point.lever_b);
            point.relative_velocity =
                relative_velocity(ea.velocity, ea.omega, point.lever_a, eb.velocity, eb.omega, point.lever_b);
            point.key = (static_cast<std::uint64_t>(ka) << 16) | kb;
            contact.add(point, springs);
          }
        }
        contact.end_group();
        pairs.history[p].assign(fresh.begin(), fresh.end());
        contact.write_pair(out.slots, p);
      }
    });
  }
};

}  // namespace

LawKernels cluster_pair_kernels() {
  return law_kernels<ClusterPair>();
}

}  // namespace polydem
