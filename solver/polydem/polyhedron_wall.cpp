#include "polydem/polyhedron_wall.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <string>

#include "polydem/body_pose.hpp"
#include "polydem/contact_law.hpp"
#include "polydem/error.hpp"
#include "polydem/geometry.hpp"
#include "polydem/patch_force.hpp"

namespace polydem {

namespace {

std::uint64_t plane_key(std::uint32_t wall, std::uint32_t triangle) {
  return (static_cast<std::uint64_t>(wall) << 32) | triangle;
}

struct TriangleContact {
  std::uint32_t wall;
  int facet;
  const WallPrism* prism;
  int vertices;  // into Scratch::vertex_pool: the prism's world vertices
  Vec3 normal;   // from the body to the wall
  double overlap;
  int first, count;  // into Scratch::points
};

struct Scratch {
  std::vector<Vec3> vertex_pool;
  ContactPointScratch points_scratch;
  std::vector<ContactPoint> found, points;
  std::vector<TriangleContact> contacts;
  std::vector<PatchPoint> group;
  std::vector<PointSpring> fresh, old;
  std::vector<WallPlane> old_planes;
  std::vector<int> seen_vertices;
};

PolyhedronView prism_view(const WallPrism& prism, const Vec3& offset, const Vec3* vertices) {
  PolyhedronView v;
  v.shape = prism.shape.get();
  v.position = prism.centroid + offset;
  v.rotation = prism.rotation;
  v.vertices = std::span<const Vec3>(vertices, prism.rest_vertices.size());
  return v;
}

// The plane with normal n between body and prism, midway, as find_common_plane would place it.
CommonPlane plane_along(const PolyhedronView& body, const PolyhedronView& prism, const Vec3& n) {
  CommonPlane plane;
  plane.normal = n;
  plane.gap = common_plane_gap(body, prism, n);
  std::size_t extreme = 0;
  for (std::size_t k = 1; k < body.vertices.size(); ++k) {
    if (n.dot(body.vertices[k]) > n.dot(body.vertices[extreme])) extreme = k;
  }
  plane.point = body.vertices[extreme] + 0.5 * plane.gap * n;
  return plane;
}

// Whether a point within `tol` of x is in the list.
bool has_near(const std::vector<PatchPoint>& points, const Vec3& x, double tol) {
  for (const PatchPoint& p : points) {
    if ((p.position - x).squaredNorm() <= tol * tol) return true;
  }
  return false;
}

struct PolyhedronWall {
  template <class Law>
  static void collide(World& w, const StepContext& ctx, KernelOutput& result) {
    if (w.vertex_position.empty()) return;
    const WallPrisms& prisms = ctx.prisms;
    const std::vector<ShapeTemplate>& templates = ctx.scene.templates;
    const NeighbourLists& lists = ctx.lists;
    const ContactTable<Law>& table = ctx.tables.get<Law>();
    const PolyhedronContact& settings = ctx.scene.polyhedron_contact;
    const MultiContact mode = ctx.scene.multi_contact;
    const double dt = ctx.dt;
    BodyContribution* out = result.slots;
    OverlapGuard& guard = result.guard;
    ContactWork& work = result.work;
    const std::size_t n = w.body_count();
    const double max_fraction = guard.max_fraction();
    const bool own_vertices = settings.points.method == ContactPointMethod::kPenetratingVertices;
    std::atomic<std::int64_t> candidates{0}, queries{0}, touching{0}, point_count{0};
    ctx.parallel.parallel_for(n, 32, [&](std::size_t begin, std::size_t end) {
      thread_local Scratch scratch;
      std::int64_t local_candidates = 0, local_queries = 0, local_touching = 0, local_points = 0;
      for (std::size_t i = begin; i < end; ++i) {
        if (w.kind[i] != ShapeKind::kPolyhedron) continue;
        WallHistory& history = w.contacts.wall[i];
        std::vector<WallPlane>& planes = history.planes;
        out[i] = BodyContribution{Vec3::Zero(), Vec3::Zero()};
        const std::uint32_t cand_begin = lists.wall_offset[i], cand_end = lists.wall_offset[i + 1];
        if (cand_begin == cand_end && history.springs.empty() && planes.empty()) continue;
        const ShapeTemplate& shape = templates[w.template_index[i]];
        const PolyhedronView body = polyhedron_view(w, shape, i);
        const double radius = w.radius[i];
        const Vec3 x = w.position[i];
        scratch.old_planes.assign(planes.begin(), planes.end());
        planes.clear();
        scratch.contacts.clear();
        scratch.points.clear();
        scratch.vertex_pool.clear();
        for (std::uint32_t k = cand_begin; k < cand_end; ++k) {
          const WallTriangleRef ref = lists.wall_refs[k];
          const WallPrism& prism = prisms[ref.wall][ref.triangle];
          const Vec3& offset = w.wall_offset[ref.wall];
          const double height = prism.normal.dot(x - prism.triangle[0] - offset);
          if (height >= radius) continue;  // the body cannot reach the triangle's plane
          // In front of the plane, the prism's nearest point to the centre is on the triangle itself.
          if (height >= 0.0) {
            const Vec3 local = x - offset;
            const Vec3& p0 = prism.triangle[0];
            if ((closest_point_on_triangle(local, p0, prism.triangle[1], prism.triangle[2]).point - local)
                    .squaredNorm() >= radius * radius)
              continue;
          }
          const int pool = static_cast<int>(scratch.vertex_pool.size());
          for (const Vec3& v : prism.rest_vertices) scratch.vertex_pool.push_back(v + offset);
          const PolyhedronView wall_view = prism_view(prism, offset, scratch.vertex_pool.data() + pool);
          // Warm start from the last plane, or, for a new contact, from the triangle's normal: the
          // centroid line of a body and a large wall prism says nothing about the contact.
          const std::uint64_t key = plane_key(ref.wall, ref.triangle);
          CommonPlaneWarmStart warm;
          warm.normal = -prism.normal;
          bool found = false;
          for (const WallPlane& old : scratch.old_planes) {
            if (old.key != key) continue;
            warm = old.warm, found = true;
          }
          ++local_candidates;
          // Apart along the last plane (or the triangle's normal): apart, no search (polyhedron_pair.hpp).
          const double last_gap = common_plane_gap(body, wall_view, warm.normal);
          if (last_gap > 0.0) {
            warm.gap = last_gap;
            planes.push_back(WallPlane{key, warm});
            scratch.vertex_pool.resize(pool);
            continue;
          }
          if (!found) warm.gap = last_gap;
          const CommonPlane plane = find_common_plane(body, wall_view, settings.plane, &warm);
          ++local_queries;
          planes.push_back(WallPlane{key, warm_start(plane)});
          if (plane.gap >= 0.0) {
            scratch.vertex_pool.resize(pool);
            continue;
          }
          find_contact_points(body, wall_view, plane, settings.points, scratch.points_scratch, scratch.found);
          const int first = static_cast<int>(scratch.points.size());
          scratch.points.insert(scratch.points.end(), scratch.found.begin(), scratch.found.end());
          scratch.contacts.push_back(TriangleContact{ref.wall, prism.facet, &prism, pool, plane.normal,
                                                     -plane.gap, first,
                                                     static_cast<int>(scratch.found.size())});
        }

        // Group the triangle contacts per facet, in the order the facets first appear.
        scratch.old.assign(history.springs.begin(), history.springs.end());
        scratch.fresh.clear();
        const typename Law::Coefficients& coeff = table.with_wall(w.template_index[i]);
        const double tol = settings.points.merge_tolerance * (radius + radius);
        Vec3 f_total = Vec3::Zero(), t_total = Vec3::Zero();
        const auto& contacts = scratch.contacts;
        for (std::size_t c = 0; c < contacts.size(); ++c) {
          bool earlier = false;
          for (std::size_t o = 0; o < c; ++o)
            earlier |= contacts[o].wall == contacts[c].wall && contacts[o].facet == contacts[c].facet;
          if (earlier) continue;
          const TriangleContact* deepest = &contacts[c];
          for (std::size_t o = c + 1; o < contacts.size(); ++o) {
            if (contacts[o].wall == contacts[c].wall && contacts[o].facet == contacts[c].facet &&
                contacts[o].overlap > deepest->overlap)
              deepest = &contacts[o];
          }
          const Vec3 normal = deepest->normal;
          scratch.group.clear();
          scratch.seen_vertices.clear();
          for (std::size_t o = c; o < contacts.size(); ++o) {
            const TriangleContact& tc = contacts[o];
            if (tc.wall != deepest->wall || tc.facet != deepest->facet) continue;
            const PolyhedronView wall_view =
                prism_view(*tc.prism, w.wall_offset[tc.wall], scratch.vertex_pool.data() + tc.vertices);
            // Every triangle of the facet is met along the deepest contact's normal: a neighbouring
            // triangle's own best plane may be its prism's side face (a sliver), a ghost of the
            // triangulation.
            std::span<const ContactPoint> found(scratch.points.data() + tc.first,
                                                static_cast<std::size_t>(tc.count));
            if (tc.normal.dot(normal) < 1.0 - 1e-12) {
              const CommonPlane plane = plane_along(body, wall_view, normal);
              if (plane.gap >= 0.0) continue;
              find_contact_points(body, wall_view, plane, settings.points, scratch.points_scratch,
                                  scratch.found);
              found = std::span<const ContactPoint>(scratch.found.data(), scratch.found.size());
            }
            for (const ContactPoint& pt : found) {
              if (own_vertices) {
                if (pt.source != ContactPointSource::kVertexOfA) continue;
                if (std::find(scratch.seen_vertices.begin(), scratch.seen_vertices.end(), pt.feature_a) !=
                    scratch.seen_vertices.end())
                  continue;
                scratch.seen_vertices.push_back(pt.feature_a);
                scratch.group.push_back(PatchPoint{pt.position, 1.0, point_key(pt, tc.prism->key_salt)});
                continue;
              }
              if (pt.source == ContactPointSource::kVertexOfB && tc.prism->interior_vertex[pt.feature_b])
                continue;
              if (pt.source == ContactPointSource::kEdgeCrossing && tc.prism->interior_edge[pt.feature_b])
                continue;
              // A body vertex over the shared edge of two triangles is found by both: once.
              if (has_near(scratch.group, pt.position, tol)) continue;
              scratch.group.push_back(
                  PatchPoint{pt.position, overlap_along_normal(body, wall_view, pt.position, normal, tol),
                             point_key(pt, tc.prism->key_salt)});
            }
          }
          if (scratch.group.empty()) {
            for (int m = deepest->first; m < deepest->first + deepest->count; ++m)
              scratch.group.push_back(PatchPoint{scratch.points[m].position, 1.0,
                                                 point_key(scratch.points[m], deepest->prism->key_salt)});
          }
          double total = 0.0;
          for (const PatchPoint& pt : scratch.group) total += pt.weight;
          if (!(total > 0.0)) {
            for (PatchPoint& pt : scratch.group) pt.weight = 1.0;
          }
          ++local_touching;
          local_points += static_cast<std::int64_t>(scratch.group.size());
          if (deepest->overlap > max_fraction * radius) guard.report(i);

          // The wall is body b of the patch: relative velocity = wall minus body material.
          const Vec3 wall_velocity = w.wall_velocity[deepest->wall];
          const auto velocity_at = [&](const Vec3& q) -> Vec3 {
            return wall_velocity - w.velocity[i] - w.angular_velocity[i].cross(q - x);
          };
          PatchForce pf =
              patch_force<Law>(coeff, scratch.group.data(), static_cast<int>(scratch.group.size()), normal,
                               deepest->overlap, radius, x, x, velocity_at, scratch.old, scratch.fresh, dt);
          if (mode == MultiContact::kSum) pf.force *= static_cast<double>(scratch.group.size());
          if (mode == MultiContact::kSum) pf.torque_a *= static_cast<double>(scratch.group.size());
          f_total -= pf.force;
          t_total += pf.torque_a;
        }
        history.springs.assign(scratch.fresh.begin(), scratch.fresh.end());
        out[i] = BodyContribution{f_total, t_total};
      }
      candidates += local_candidates, queries += local_queries, touching += local_touching,
          point_count += local_points;
    });
    work.candidates += candidates, work.plane_queries += queries, work.touching += touching,
        work.contact_points += point_count;
  }
};

}  // namespace

LawKernels polyhedron_wall_kernels() {
  return law_kernels<PolyhedronWall>();
}

}  // namespace polydem
