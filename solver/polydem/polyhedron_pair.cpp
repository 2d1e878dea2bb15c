#include "polydem/polyhedron_pair.hpp"

#include <algorithm>
#include <atomic>

#include "polydem/contact_law.hpp"

namespace polydem {

namespace {

struct Scratch {
  ContactPointScratch points_scratch;
  std::vector<ContactPoint> points;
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

}  // namespace

PolyhedronView polyhedron_view(const World& w, const ShapeTemplate& shape, std::size_t i) {
  PolyhedronView v;
  v.shape = shape.polyhedron.get();
  v.position = w.position[i];
  v.rotation = w.orientation[i].toRotationMatrix();
  v.vertices = std::span<const Vec3>(w.vertex_position.data() + w.vertex_begin[i],
                                     static_cast<std::size_t>(v.shape->vertex_count()));
  return v;
}

void pose_vertices(World& w, const std::vector<ShapeTemplate>& templates, const Parallelism& parallel) {
  if (w.vertex_position.empty()) return;
  parallel.parallel_for(w.body_count(), 256, [&](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) {
      const std::uint32_t first = w.vertex_begin[i];
      if (first == kNoElements) continue;
      const std::vector<Vec3>& local = templates[w.template_index[i]].polyhedron->vertices();
      const Mat3 r = w.orientation[i].toRotationMatrix();
      for (std::size_t k = 0; k < local.size(); ++k)
        w.vertex_position[first + k] = w.position[i] + r * local[k];
    }
  });
}

void collide_polyhedron_pairs(World& w, const std::vector<ShapeTemplate>& templates,
                              const ContactTable& table, const PolyhedronContact& settings, MultiContact mode,
                              double dt, const Parallelism& parallel, BodyContribution* out,
                              OverlapGuard& guard, PolyhedronWork& work) {
  PolyhedronPairs& pairs = w.polyhedron_pairs;
  if (pairs.size() == 0) return;
  const double max_fraction = guard.max_fraction();
  const bool own_vertices = settings.points.method == ContactPointMethod::kPenetratingVertices;
  std::atomic<std::int64_t> queries{0}, touching{0}, point_count{0};
  parallel.parallel_for(pairs.size(), 16, [&](std::size_t begin, std::size_t end) {
    thread_local Scratch scratch;
    std::int64_t local_queries = 0, local_touching = 0, local_points = 0;
    for (std::size_t p = begin; p < end; ++p) {
      const std::uint32_t a = pairs.a[p], b = pairs.b[p];
      PlaneHistory& h = pairs.history[p];
      const double reach = w.radius[a] + w.radius[b];
      out[2 * p] = BodyContribution{Vec3::Zero(), Vec3::Zero()};
      out[2 * p + 1] = BodyContribution{Vec3::Zero(), Vec3::Zero()};
      if ((w.position[b] - w.position[a]).squaredNorm() >= reach * reach) {
        h = PlaneHistory{Vec3::UnitZ(), 0.0, Vec3::Zero(), 0};
        continue;
      }
      const PolyhedronView va = polyhedron_view(w, templates[w.template_index[a]], a);
      const PolyhedronView vb = polyhedron_view(w, templates[w.template_index[b]], b);
      CommonPlaneWarmStart warm;
      if (h.valid) warm.normal = h.normal, warm.gap = h.gap;
      const CommonPlane plane = find_common_plane(va, vb, settings.plane, h.valid ? &warm : nullptr);
      ++local_queries;
      h.normal = plane.normal, h.gap = plane.gap, h.valid = 1;
      if (plane.gap >= 0.0) {
        h.spring = Vec3::Zero();
        continue;
      }
      find_contact_points(va, vb, plane, settings.points, scratch.points_scratch, scratch.points);
      const std::vector<ContactPoint>& points = scratch.points;
      if (points.empty()) continue;  // cannot happen: find_contact_points falls back to the plane point
      ++local_touching;
      local_points += static_cast<std::int64_t>(points.size());
      const double overlap = -plane.gap;
      if (overlap > max_fraction * std::min(w.radius[a], w.radius[b])) guard.report(p);

      const Vec3 c = centroid(points, ContactPointSource::kPlanePoint, false);
      const Vec3 rel = w.velocity[b] + w.angular_velocity[b].cross(c - w.position[b]) - w.velocity[a] -
                       w.angular_velocity[a].cross(c - w.position[a]);
      Vec3 f;
      contact_force(table.between(w.template_index[a], w.template_index[b]), plane.normal.data(), overlap,
                    rel.data(), h.spring.data(), dt, f.data());
      if (mode == MultiContact::kSum) f *= static_cast<double>(points.size());
      Vec3 ca = c, cb = c;
      if (own_vertices) {
        // Each body at its own penetrating vertices; a body with none (only possible within the
        // tolerances) takes the common centroid.
        const Vec3 pa = centroid(points, ContactPointSource::kVertexOfA, true);
        const Vec3 pb = centroid(points, ContactPointSource::kVertexOfB, true);
        if (pa.allFinite()) ca = pa;
        if (pb.allFinite()) cb = pb;
      }
      out[2 * p] = BodyContribution{-f, (ca - w.position[a]).cross(-f)};
      out[2 * p + 1] = BodyContribution{f, (cb - w.position[b]).cross(f)};
    }
    queries += local_queries, touching += local_touching, point_count += local_points;
  });
  work.plane_queries += queries, work.touching += touching, work.contact_points += point_count;
}

}  // namespace polydem
