#include "polydem/sphere_polyhedron.hpp"

#include <cmath>
#include <limits>

#include "polydem/body_pose.hpp"
#include "polydem/contact_assembler.hpp"
#include "polydem/error.hpp"
#include "polydem/geometry.hpp"
#include "polydem/polyhedron_pair.hpp"

namespace polydem {

PolyhedronDistance distance_to_polyhedron(const PolyhedronView& body, const Vec3& x) {
  const PolyhedronShape& s = *body.shape;
  double deepest = -std::numeric_limits<double>::infinity();
  int deepest_face = 0;
  PolyhedronDistance best{std::numeric_limits<double>::infinity(), x, Vec3::UnitZ()};
  for (int f = 0; f < s.face_count(); ++f) {
    const Vec3 n = body.face_normal(f);
    const std::span<const int> loop = s.face_loop(f);
    const double height = n.dot(x - body.vertices[loop[0]]);
    if (height > deepest) deepest = height, deepest_face = f;
    if (height <= 0.0) continue;
    for (std::size_t k = 1; k + 1 < loop.size(); ++k) {
      const Vec3 q = closest_point_on_triangle(x, body.vertices[loop[0]], body.vertices[loop[k]],
                                               body.vertices[loop[k + 1]])
                         .point;
      const double d = (x - q).norm();
      if (d < best.distance) best.distance = d, best.point = q;
    }
  }
  if (deepest <= 0.0) {
    // Inside: out through the nearest face plane.
    const Vec3 n = body.face_normal(deepest_face);
    return {deepest, x - deepest * n, n};
  }
  best.normal = best.distance > 0.0 ? Vec3((x - best.point) / best.distance) : body.face_normal(deepest_face);
  return best;
}

namespace {

struct SpherePolyhedron {
  template <class Law>
  static void collide(World& w, const StepContext& ctx, KernelOutput& out) {
    PairList<PointSprings>& pairs = w.contacts.sphere_polyhedron;
    if (pairs.size() == 0) return;
    const std::vector<ShapeTemplate>& templates = ctx.scene.templates;
    const ContactTable<Law>& table = ctx.tables.get<Law>();
    const GroupRule rule =
        ctx.scene.multi_contact == MultiContact::kMean ? GroupRule::kMean : GroupRule::kSum;
    const double max_fraction = out.guard.max_fraction();
    ctx.parallel.parallel_for(pairs.size(), 32, [&](std::size_t begin, std::size_t end) {
      thread_local PointSprings fresh;
      for (std::size_t p = begin; p < end; ++p) {
        // s: the sphere or cluster (body A of the points), q: the polyhedron (B); the slots stay those of
        // the pair's a and b.
        const bool a_is_polyhedron = w.kind[pairs.a[p]] == ShapeKind::kPolyhedron;
        const std::uint32_t q = a_is_polyhedron ? pairs.a[p] : pairs.b[p];
        const std::uint32_t s = a_is_polyhedron ? pairs.b[p] : pairs.a[p];
        const double reach = w.radius[s] + w.radius[q];
        PointSprings& springs = pairs.history[p];
        if (w.asleep[s] & w.asleep[q]) {  // two sleeping bodies: not evaluated, the springs kept
          write_apart(out.slots, p);
          continue;
        }
        if ((w.position[s] - w.position[q]).squaredNorm() >= reach * reach) {
          springs.clear();
          write_apart(out.slots, p);
          continue;
        }
        const ShapeTemplate& ts = templates[w.template_index[s]];
        const PolyhedronView vq = polyhedron_view(w, templates[w.template_index[q]], q);
        const bool cluster = w.kind[s] == ShapeKind::kCluster;
        fresh.clear();
        ContactAssembler<Law> contact(table.between(w.template_index[s], w.template_index[q]), ctx.dt);
        contact.begin_group(rule);
        for (std::size_t k = 0; k < ts.sphere_radii.size(); ++k) {
          const double r = ts.sphere_radii[k];
          const Vec3& c = cluster ? w.element_position[w.element_begin[s] + k] : w.position[s];
          if ((c - w.position[q]).squaredNorm() >= (r + w.radius[q]) * (r + w.radius[q])) continue;
          const PolyhedronDistance d = distance_to_polyhedron(vq, c);
          if (d.distance >= r) continue;
          ForcePoint point;
          point.overlap = r - d.distance;
          if (point.overlap > max_fraction * std::min(r, w.radius[q])) out.guard.report(p);
          // Normal from the sphere to the polyhedron; the force acts midway through the overlap.
          point.normal = -d.normal;
          const Vec3 x = c + (r - 0.5 * point.overlap) * point.normal;
          point.lever_a = x - w.position[s];
          point.lever_b = x - w.position[q];
          point.relative_velocity = relative_velocity(w.velocity[s], w.angular_velocity[s], point.lever_a,
                                                      w.velocity[q], w.angular_velocity[q], point.lever_b);
          point.radius = r;  // the polyhedron is flat where the sphere meets it
          point.key = k;
          contact.add(point, KeyedSprings{springs.data(), springs.size(), &fresh});
        }
        contact.end_group();
        springs.assign(fresh.begin(), fresh.end());
        contact.write_pair(out.slots, p, a_is_polyhedron);
      }
    });
  }
};

}  // namespace

LawKernels sphere_polyhedron_kernels() {
  return law_kernels<SpherePolyhedron>();
}

}  // namespace polydem
