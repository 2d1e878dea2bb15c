#include "polydem/sphere_polyhedron.hpp"

#include <cmath>
#include <limits>

#include "polydem/body_pose.hpp"
#include "polydem/contact_law.hpp"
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
  static void collide(World& w, const StepContext& ctx, KernelOutput& result) {
    PairList<PointSprings>& pairs = w.contacts.sphere_polyhedron;
    if (pairs.size() == 0) return;
    const std::vector<ShapeTemplate>& templates = ctx.scene.templates;
    const ContactTable<Law>& table = ctx.tables.get<Law>();
    const MultiContact mode = ctx.scene.multi_contact;
    const double dt = ctx.dt;
    BodyContribution* out = result.slots;
    OverlapGuard& guard = result.guard;
    const double max_fraction = guard.max_fraction();
    ctx.parallel.parallel_for(pairs.size(), 32, [&](std::size_t begin, std::size_t end) {
      thread_local PointSprings fresh;
      for (std::size_t p = begin; p < end; ++p) {
        out[2 * p] = BodyContribution{Vec3::Zero(), Vec3::Zero()};
        out[2 * p + 1] = BodyContribution{Vec3::Zero(), Vec3::Zero()};
        // s: the sphere or cluster, q: the polyhedron; the slots stay those of a and b.
        const bool a_is_polyhedron = w.kind[pairs.a[p]] == ShapeKind::kPolyhedron;
        const std::uint32_t q = a_is_polyhedron ? pairs.a[p] : pairs.b[p];
        const std::uint32_t s = a_is_polyhedron ? pairs.b[p] : pairs.a[p];
        const double reach = w.radius[s] + w.radius[q];
        PointSprings& springs = pairs.history[p];
        if ((w.position[s] - w.position[q]).squaredNorm() >= reach * reach) {
          springs.clear();
          continue;
        }
        const ShapeTemplate& ts = templates[w.template_index[s]];
        const PolyhedronView vq = polyhedron_view(w, templates[w.template_index[q]], q);
        const typename Law::Coefficients& coeff = table.between(w.template_index[s], w.template_index[q]);
        const bool cluster = w.kind[s] == ShapeKind::kCluster;
        fresh.clear();
        Vec3 force_q = Vec3::Zero(), torque_s = Vec3::Zero(), torque_q = Vec3::Zero();
        int contacts = 0;
        for (std::size_t k = 0; k < ts.sphere_radii.size(); ++k) {
          const double r = ts.sphere_radii[k];
          const Vec3& c = cluster ? w.element_position[w.element_begin[s] + k] : w.position[s];
          if ((c - w.position[q]).squaredNorm() >= (r + w.radius[q]) * (r + w.radius[q])) continue;
          const PolyhedronDistance d = distance_to_polyhedron(vq, c);
          if (d.distance >= r) continue;
          const double overlap = r - d.distance;
          if (overlap > max_fraction * std::min(r, w.radius[q])) guard.report(p);
          // Normal from the sphere to the polyhedron; the force acts midway through the overlap.
          const Vec3 n = -d.normal;
          const Vec3 x = c + (r - 0.5 * overlap) * n;
          const Vec3 rel = w.velocity[q] + w.angular_velocity[q].cross(x - w.position[q]) - w.velocity[s] -
                           w.angular_velocity[s].cross(x - w.position[s]);
          Vec3 spring = find_spring(springs.data(), springs.size(), k);
          Vec3 f;  // on the polyhedron
          Law::force(coeff, ContactKinematics{n.data(), overlap, rel.data(), r}, spring.data(), dt, f.data());
          fresh.push_back(PointSpring{k, spring});
          force_q += f;
          torque_s += (x - w.position[s]).cross(-f);
          torque_q += (x - w.position[q]).cross(f);
          ++contacts;
        }
        springs.assign(fresh.begin(), fresh.end());
        if (contacts == 0) continue;
        if (mode == MultiContact::kMean && contacts > 1) {
          const double inv = 1.0 / contacts;
          force_q *= inv, torque_s *= inv, torque_q *= inv;
        }
        const BodyContribution on_s{-force_q, torque_s}, on_q{force_q, torque_q};
        out[2 * p] = a_is_polyhedron ? on_q : on_s;
        out[2 * p + 1] = a_is_polyhedron ? on_s : on_q;
      }
    });
  }
};

}  // namespace

LawKernels sphere_polyhedron_kernels() {
  return law_kernels<SpherePolyhedron>();
}

}  // namespace polydem
