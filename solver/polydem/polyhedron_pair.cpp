#include "polydem/polyhedron_pair.hpp"

#include <algorithm>
#include <atomic>
#include <limits>

#include "polydem/body_pose.hpp"
#include "polydem/contact_law.hpp"
#include "polydem/patch_force.hpp"

namespace polydem {

namespace {

struct Scratch {
  ContactPointScratch points_scratch;
  std::vector<ContactPoint> points;
  std::vector<PatchPoint> patch;
  std::vector<PointSpring> fresh;
};

Vec3 centroid(const std::vector<ContactPoint>& points, ContactPointSource only, bool filter) {
  Vec3 sum = Vec3::Zero();
  int n = 0;
  for (const ContactPoint& p : points) {
    if (filter && p.source != only) continue;
    sum += p.position;
    ++n;
  }
  return n > 0 ? Vec3(sum / n) : Vec3::Constant(std::numeric_limits<double>::quiet_NaN());
}

struct PolyhedronPair {
  template <class Law>
  static void collide(World& w, const StepContext& ctx, KernelOutput& result) {
    PairList<PolyhedronHistory>& pairs = w.contacts.polyhedron;
    if (pairs.size() == 0) return;
    const std::vector<ShapeTemplate>& templates = ctx.scene.templates;
    const ContactTable<Law>& table = ctx.tables.get<Law>();
    const PolyhedronContact& settings = ctx.scene.polyhedron_contact;
    const MultiContact mode = ctx.scene.multi_contact;
    const double dt = ctx.dt;
    BodyContribution* out = result.slots;
    OverlapGuard& guard = result.guard;
    ContactWork& work = result.work;
    const double max_fraction = guard.max_fraction();
    const bool own_vertices = settings.points.method == ContactPointMethod::kPenetratingVertices;
    std::atomic<std::int64_t> candidates{0}, queries{0}, touching{0}, point_count{0};
    ctx.parallel.parallel_for(pairs.size(), 16, [&](std::size_t begin, std::size_t end) {
      thread_local Scratch scratch;
      std::int64_t local_candidates = 0, local_queries = 0, local_touching = 0, local_points = 0;
      for (std::size_t p = begin; p < end; ++p) {
        const std::uint32_t a = pairs.a[p], b = pairs.b[p];
        PlaneHistory& h = pairs.history[p].plane;
        std::vector<PointSpring>& springs = pairs.history[p].springs;
        const double reach = w.radius[a] + w.radius[b];
        out[2 * p] = BodyContribution{Vec3::Zero(), Vec3::Zero()};
        out[2 * p + 1] = BodyContribution{Vec3::Zero(), Vec3::Zero()};
        if ((w.position[b] - w.position[a]).squaredNorm() >= reach * reach) {
          h = PlaneHistory{};
          springs.clear();
          continue;
        }
        const PolyhedronView va = polyhedron_view(w, templates[w.template_index[a]], a);
        const PolyhedronView vb = polyhedron_view(w, templates[w.template_index[b]], b);
        ++local_candidates;
        // Apart along the last plane (or the centroid line): apart, no search needed.
        const Vec3 last = h.valid ? h.warm.normal : Vec3((w.position[b] - w.position[a]).normalized());
        const double last_gap = common_plane_gap(va, vb, last);
        if (last_gap > 0.0) {
          h.warm.normal = last, h.warm.gap = last_gap, h.valid = 1;
          springs.clear();
          continue;
        }
        const CommonPlane plane = find_common_plane(va, vb, settings.plane, h.valid ? &h.warm : nullptr);
        ++local_queries;
        h.warm = warm_start(plane), h.valid = 1;
        if (plane.gap >= 0.0) {
          springs.clear();
          continue;
        }
        find_contact_points(va, vb, plane, settings.points, scratch.points_scratch, scratch.points);
        const std::vector<ContactPoint>& points = scratch.points;
        if (points.empty()) continue;  // cannot happen: find_contact_points falls back to the plane point
        ++local_touching;
        local_points += static_cast<std::int64_t>(points.size());
        const double overlap = -plane.gap;
        if (overlap > max_fraction * std::min(w.radius[a], w.radius[b])) guard.report(p);

        const typename Law::Coefficients& coeff = table.between(w.template_index[a], w.template_index[b]);
        const auto velocity_at = [&](const Vec3& x) -> Vec3 {
          return w.velocity[b] + w.angular_velocity[b].cross(x - w.position[b]) - w.velocity[a] -
                 w.angular_velocity[a].cross(x - w.position[a]);
        };
        const double count = static_cast<double>(points.size());
        const double radius = w.radius[a] * w.radius[b] / reach;
        scratch.fresh.clear();
        if (own_vertices) {
          // Approach #1 as the paper has it: one overlap for every point, and each body at the centroid
          // of its own penetrating vertices (a body with none, possible only within the tolerances, takes
          // the common centroid); one spring for the pair.
          const Vec3 c = centroid(points, ContactPointSource::kPlanePoint, false);
          const Vec3 rel = velocity_at(c);
          Vec3 spring = springs.empty() ? Vec3::Zero() : springs.front().spring;
          Vec3 f;
          Law::force(coeff, ContactKinematics{plane.normal.data(), overlap, rel.data(), radius},
                     spring.data(), dt, f.data());
          springs.assign(1, PointSpring{0, spring});
          if (mode == MultiContact::kSum) f *= count;
          Vec3 ca = centroid(points, ContactPointSource::kVertexOfA, true);
          Vec3 cb = centroid(points, ContactPointSource::kVertexOfB, true);
          if (!ca.allFinite()) ca = c;
          if (!cb.allFinite()) cb = c;
          out[2 * p] = BodyContribution{-f, (ca - w.position[a]).cross(-f)};
          out[2 * p + 1] = BodyContribution{f, (cb - w.position[b]).cross(f)};
          continue;
        }
        // Approach #2: the weighted mean of the point forces (patch_force.hpp).
        const double tolerance = settings.points.inside_tolerance * reach;
        scratch.patch.clear();
        double total = 0.0;
        for (const ContactPoint& pt : points) {
          const double weight = overlap_along_normal(va, vb, pt.position, plane.normal, tolerance);
          scratch.patch.push_back(PatchPoint{pt.position, weight, point_key(pt)});
          total += weight;
        }
        if (!(total > 0.0)) {
          for (PatchPoint& pt : scratch.patch) pt.weight = 1.0;
        }
        PatchForce pf = patch_force<Law>(coeff, scratch.patch.data(), static_cast<int>(scratch.patch.size()),
                                         plane.normal, overlap, radius, w.position[a], w.position[b],
                                         velocity_at, springs, scratch.fresh, dt);
        springs.assign(scratch.fresh.begin(), scratch.fresh.end());
        if (mode == MultiContact::kSum) pf.force *= count, pf.torque_a *= count, pf.torque_b *= count;
        out[2 * p] = BodyContribution{-pf.force, pf.torque_a};
        out[2 * p + 1] = BodyContribution{pf.force, pf.torque_b};
      }
      candidates += local_candidates, queries += local_queries, touching += local_touching,
          point_count += local_points;
    });
    work.candidates += candidates, work.plane_queries += queries, work.touching += touching,
        work.contact_points += point_count;
  }
};

}  // namespace

LawKernels polyhedron_pair_kernels() {
  return law_kernels<PolyhedronPair>();
}

}  // namespace polydem
