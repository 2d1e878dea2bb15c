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

WallPrism make_prism(const Wall& wall, std::size_t wall_index, std::size_t t, double depth,
                     const std::vector<char>& interior_edge, const std::vector<char>& boundary_vertex) {
  const auto& tri = wall.triangles[t];
  const Vec3 n = wall.normals[t];
  std::vector<Vec3> v;
  for (int k = 0; k < 3; ++k) v.push_back(wall.vertices[tri[k]]);
  for (int k = 0; k < 3; ++k) v.push_back(wall.vertices[tri[k]] - depth * n);
  // Top (0 1 2) faces +n by the wall's winding; the rest is oriented outward from the prism's centre.
  std::vector<std::array<int, 3>> faces = {{0, 1, 2}, {3, 5, 4}};
  for (int k = 0; k < 3; ++k) {
    const int a = k, b = (k + 1) % 3;
    faces.push_back({a, b + 3, b});
    faces.push_back({a, a + 3, b + 3});
  }
  const Vec3 centre = (v[0] + v[1] + v[2] + v[3] + v[4] + v[5]) / 6.0;
  for (auto& f : faces) {
    const Vec3 normal = (v[f[1]] - v[f[0]]).cross(v[f[2]] - v[f[0]]);
    if (normal.dot((v[f[0]] + v[f[1]] + v[f[2]]) / 3.0 - centre) < 0.0) std::swap(f[1], f[2]);
  }
  WallPrism prism;
  prism.shape = std::make_shared<const PolyhedronShape>(PolyhedronShape::from_triangles(
      v, faces, "wall '" + wall.name + "' triangle " + std::to_string(t) + " (prism)"));
  const PolyhedronShape& s = *prism.shape;
  prism.rotation = s.input_rotation();
  prism.centroid = s.input_centroid();
  prism.normal = n;
  prism.triangle = {v[0], v[1], v[2]};
  prism.facet = wall.facet[t];
  prism.key_salt = (static_cast<std::uint64_t>(wall_index) << 18) | t;
  // Which input vertex each shape vertex is (all six survive: each has three faces).
  std::vector<int> input_of(s.vertex_count(), -1);
  for (int k = 0; k < s.vertex_count(); ++k) {
    const Vec3 x = prism.rotation * s.vertices()[k] + prism.centroid;
    prism.rest_vertices.push_back(x);
    double best = std::numeric_limits<double>::infinity();
    for (int m = 0; m < 6; ++m) {
      const double d = (x - v[m]).squaredNorm();
      if (d < best) best = d, input_of[k] = m;
    }
  }
  prism.interior_vertex.assign(s.vertex_count(), 0);
  for (int k = 0; k < s.vertex_count(); ++k)
    prism.interior_vertex[k] = input_of[k] < 3 && !boundary_vertex[tri[input_of[k]]];
  prism.interior_edge.assign(s.edge_count(), 0);
  for (int e = 0; e < s.edge_count(); ++e) {
    const int m0 = input_of[s.edges()[e].vertices[0]], m1 = input_of[s.edges()[e].vertices[1]];
    if (m0 >= 3 || m1 >= 3) continue;
    // The triangle's edge k joins its vertices k and k + 1.
    const int k = (m1 == (m0 + 1) % 3) ? m0 : m1;
    prism.interior_edge[e] = interior_edge[wall.edges[t][k]];
  }
  return prism;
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

}  // namespace

WallPrisms build_wall_prisms(const std::vector<Wall>& walls, double depth) {
  WallPrisms prisms(walls.size());
  for (std::size_t w = 0; w < walls.size(); ++w) {
    const Wall& wall = walls[w];
    // Point-spring keys hold the triangle in 18 bits (patch_force.hpp).
    if (wall.triangles.size() >= (1u << 18))
      throw InputError("wall '" + wall.name +
                       "': more than 262143 triangles are not supported with polyhedra");
    // An edge inside a facet: two triangles, both of one facet (edge_facets lists distinct facets, so
    // such an edge and an open edge both read {f, -1}; the triangle count tells them apart).
    std::vector<int> uses(wall.edge_count, 0);
    for (const auto& edges : wall.edges)
      for (int e : edges) ++uses[e];
    std::vector<char> interior_edge(wall.edge_count, 0);
    for (int e = 0; e < wall.edge_count; ++e) interior_edge[e] = uses[e] == 2 && wall.edge_facets[e][1] < 0;
    std::vector<char> boundary_vertex(wall.vertices.size(), 0);
    for (std::size_t t = 0; t < wall.triangles.size(); ++t) {
      for (int k = 0; k < 3; ++k) {
        if (interior_edge[wall.edges[t][k]]) continue;
        boundary_vertex[wall.triangles[t][k]] = boundary_vertex[wall.triangles[t][(k + 1) % 3]] = 1;
      }
    }
    for (std::size_t t = 0; t < wall.triangles.size(); ++t)
      prisms[w].push_back(make_prism(wall, w, t, depth, interior_edge, boundary_vertex));
  }
  return prisms;
}

void collide_polyhedron_wall(World& w, const WallPrisms& prisms, const std::vector<ShapeTemplate>& templates,
                             const NeighbourLists& lists, const ContactTable& table,
                             const PolyhedronContact& settings, MultiContact mode, double dt,
                             const Parallelism& parallel, std::vector<Vec3>& force, std::vector<Vec3>& torque,
                             OverlapGuard& guard, PolyhedronWork& work) {
  if (w.vertex_position.empty()) return;
  const std::size_t n = w.body_count();
  const double max_fraction = guard.max_fraction();
  const bool own_vertices = settings.points.method == ContactPointMethod::kPenetratingVertices;
  std::atomic<std::int64_t> candidates{0}, queries{0}, touching{0}, point_count{0};
  parallel.parallel_for(n, 32, [&](std::size_t begin, std::size_t end) {
    thread_local Scratch scratch;
    std::int64_t local_candidates = 0, local_queries = 0, local_touching = 0, local_points = 0;
    for (std::size_t i = begin; i < end; ++i) {
      if (w.kind[i] != ShapeKind::kPolyhedron) continue;
      WallPlanes& planes = w.wall_planes[i];
      force[i] = Vec3::Zero();
      torque[i] = Vec3::Zero();
      const std::uint32_t cand_begin = lists.wall_offset[i], cand_end = lists.wall_offset[i + 1];
      if (cand_begin == cand_end && w.wall_point_springs[i].empty() && planes.count == 0) continue;
      const ShapeTemplate& shape = templates[w.template_index[i]];
      const PolyhedronView body = polyhedron_view(w, shape, i);
      const double radius = w.radius[i];
      const Vec3 x = w.position[i];
      // Copy out only the planes in use (a full WallPlanes is 2 kB per body and step).
      scratch.old_planes.assign(planes.items.begin(), planes.items.begin() + planes.count);
      planes.count = 0;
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
        if (planes.count == kMaxWallPlanes)
          throw SimulationError("body " + std::to_string(w.id[i]) + " is near more than " +
                                std::to_string(kMaxWallPlanes) + " wall triangles");
        ++local_candidates;
        // Apart along the last plane (or the triangle's normal): apart, no search (polyhedron_pair.hpp).
        const double last_gap = common_plane_gap(body, wall_view, warm.normal);
        if (last_gap > 0.0) {
          warm.gap = last_gap;
          planes.items[planes.count++] = WallPlane{key, warm};
          scratch.vertex_pool.resize(pool);
          continue;
        }
        if (!found) warm.gap = last_gap;
        const CommonPlane plane = find_common_plane(body, wall_view, settings.plane, &warm);
        ++local_queries;
        planes.items[planes.count++] = WallPlane{key, warm_start(plane)};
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
      scratch.old.assign(w.wall_point_springs[i].begin(), w.wall_point_springs[i].end());
      scratch.fresh.clear();
      const ContactCoefficients& coeff = table.with_wall(w.template_index[i]);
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
          // triangle's own best plane may be its prism's side face (a sliver), a ghost of the triangulation.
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
            patch_force(coeff, scratch.group.data(), static_cast<int>(scratch.group.size()), normal,
                        deepest->overlap, x, x, velocity_at, scratch.old, scratch.fresh, dt);
        if (mode == MultiContact::kSum) pf.force *= static_cast<double>(scratch.group.size());
        if (mode == MultiContact::kSum) pf.torque_a *= static_cast<double>(scratch.group.size());
        f_total -= pf.force;
        t_total += pf.torque_a;
      }
      w.wall_point_springs[i].assign(scratch.fresh.begin(), scratch.fresh.end());
      force[i] = f_total;
      torque[i] = t_total;
    }
    candidates += local_candidates, queries += local_queries, touching += local_touching,
        point_count += local_points;
  });
  work.candidates += candidates, work.plane_queries += queries, work.touching += touching,
      work.contact_points += point_count;
}

}  // namespace polydem
