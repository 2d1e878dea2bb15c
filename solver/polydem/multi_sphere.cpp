#include "polydem/multi_sphere.hpp"

#include <algorithm>

#include "polydem/error.hpp"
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
int prune(const BodyElements& e, const Vec3& other_center, double other_radius, std::uint16_t* out) {
  int n = 0;
  for (std::size_t k = 0; k < e.count; ++k) {
    const double reach = e.shape->sphere_radii[k] + other_radius;
    if ((e.centers[k] - other_center).squaredNorm() < reach * reach) out[n++] = static_cast<std::uint16_t>(k);
  }
  return n;
}

// Material velocity at a contact sphere's centre; exactly the body velocity for a sphere at the centre
// of mass, so a single-sphere cluster matches a sphere bit for bit.
Vec3 element_velocity(const BodyElements& e, std::size_t k, bool at_center) {
  return at_center ? e.velocity : Vec3(e.velocity + e.omega.cross(e.centers[k] - e.position));
}

// Adds `v` to an accumulator that starts empty: the first term is copied, not added to zero, so a single
// contact gives bitwise the value a sphere pair gives (0 + -0 would turn into +0).
void accumulate(Vec3& sum, const Vec3& v, bool first) {
  if (first) {
    sum = v;
  } else {
    sum += v;
  }
}

struct ClusterPair {
  template <class Law>
  static void collide(World& w, const StepContext& ctx, KernelOutput& result) {
    PairList<PointSprings>& pairs = w.contacts.cluster;
    const std::vector<ShapeTemplate>& templates = ctx.scene.templates;
    const ContactTable<Law>& table = ctx.tables.get<Law>();
    const MultiContact mode = ctx.scene.multi_contact;
    const double dt = ctx.dt;
    BodyContribution* out = result.slots;
    OverlapGuard& guard = result.guard;
    const double max_fraction = guard.max_fraction();
    ctx.parallel.parallel_for(pairs.size(), 64, [&](std::size_t begin, std::size_t end) {
      std::uint16_t cand_a[256], cand_b[256];
      thread_local PointSprings fresh;
      for (std::size_t p = begin; p < end; ++p) {
        const std::uint32_t a = pairs.a[p], b = pairs.b[p];
        // Bounding spheres first: most candidate pairs do not touch.
        const double reach = w.radius[a] + w.radius[b];
        if ((w.position[b] - w.position[a]).squaredNorm() >= reach * reach) {
          pairs.history[p].clear();
          out[2 * p] = BodyContribution{Vec3::Zero(), Vec3::Zero()};
          out[2 * p + 1] = BodyContribution{Vec3::Zero(), Vec3::Zero()};
          continue;
        }
        const BodyElements ea = elements_of(w, templates, a);
        const BodyElements eb = elements_of(w, templates, b);
        const typename Law::Coefficients& coeff = table.between(w.template_index[a], w.template_index[b]);
        const int na = prune(ea, eb.position, w.radius[b], cand_a);
        const int nb = prune(eb, ea.position, w.radius[a], cand_b);
        // The previous springs are read from the pair's list; the new ones collect in a scratch list that
        // replaces it at the end (assign keeps the capacity).
        const PointSprings& old = pairs.history[p];
        const int old_count = static_cast<int>(old.size());
        fresh.clear();
        Vec3 force_b = Vec3::Zero(), torque_a = Vec3::Zero(), torque_b = Vec3::Zero();
        int contacts = 0;
        for (int ia = 0; ia < na; ++ia) {
          const std::uint16_t ka = cand_a[ia];
          const bool center_a = ea.shape->sphere_centers[ka].isZero(0.0);
          Vec3 va;  // computed at the first touch only
          bool va_known = false;
          const SphereState sa{ea.centers[ka].data(), va.data(), ea.omega.data(), ea.shape->sphere_radii[ka]};
          for (int ib = 0; ib < nb; ++ib) {
            const std::uint16_t kb = cand_b[ib];
            const double touch = sa.radius + eb.shape->sphere_radii[kb];
            if ((eb.centers[kb] - ea.centers[ka]).squaredNorm() >= touch * touch) continue;
            if (!va_known) va = element_velocity(ea, ka, center_a), va_known = true;
            const bool center_b = eb.shape->sphere_centers[kb].isZero(0.0);
            const Vec3 vb = element_velocity(eb, kb, center_b);
            const SphereState sb{eb.centers[kb].data(), vb.data(), eb.omega.data(),
                                 eb.shape->sphere_radii[kb]};
            const std::uint64_t key = (static_cast<std::uint64_t>(ka) << 16) | kb;
            Vec3 spring = find_spring(old.data(), static_cast<std::size_t>(old_count), key);
            SphereContactForce c;
            if (!sphere_contact<Law>(sa, sb, coeff, spring.data(), dt, c)) continue;
            if (c.overlap > max_fraction * std::min(sa.radius, sb.radius)) guard.report(p);
            fresh.push_back(PointSpring{key, spring});
            const Vec3 f(c.force[0], c.force[1], c.force[2]);
            Vec3 ta(c.torque_a[0], c.torque_a[1], c.torque_a[2]);
            Vec3 tb(c.torque_b[0], c.torque_b[1], c.torque_b[2]);
            // Moments about the master bodies' centres of mass (eq. 4): lever x force plus the torque
            // about the contact sphere's centre.
            if (!center_a) ta += (ea.centers[ka] - ea.position).cross(-f);
            if (!center_b) tb += (eb.centers[kb] - eb.position).cross(f);
            accumulate(force_b, f, contacts == 0);
            accumulate(torque_a, ta, contacts == 0);
            accumulate(torque_b, tb, contacts == 0);
            ++contacts;
          }
        }
        pairs.history[p].assign(fresh.begin(), fresh.end());
        if (contacts == 0) {
          out[2 * p] = BodyContribution{Vec3::Zero(), Vec3::Zero()};
          out[2 * p + 1] = BodyContribution{Vec3::Zero(), Vec3::Zero()};
          continue;
        }
        if (mode == MultiContact::kMean && contacts > 1) {
          const double inv = 1.0 / contacts;
          force_b *= inv, torque_a *= inv, torque_b *= inv;
        }
        out[2 * p] = BodyContribution{-force_b, torque_a};
        out[2 * p + 1] = BodyContribution{force_b, torque_b};
      }
    });
  }
};

}  // namespace

LawKernels cluster_pair_kernels() {
  return law_kernels<ClusterPair>();
}

}  // namespace polydem
