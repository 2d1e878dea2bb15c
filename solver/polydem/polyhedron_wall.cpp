#include "polydem/polyhedron_wall.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <string>

#include "polydem/contact_law.hpp"
#include "polydem/error.hpp"
#include "polydem/geometry.hpp"

namespace polydem {

namespace {

std::uint64_t plane_key(std::uint32_t wall, std::uint32_t triangle) {
  return (static_cast<std::uint64_t>(wall) << 32) | triangle;
}

// Same layout as the facet keys of sphere_wall.cpp (wall << 40, kind 0 = facet).
std::uint64_t facet_key(std::uint32_t wall, int facet) {
  return (static_cast<std::uint64_t>(wall) << 40) | static_cast<std::uint64_t>(facet);
}

WallPrism make_prism(const Wall& wall, std::size_t t, double depth,
                     const std::vector<char>& boundary_vertex) {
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
  prism.corner = v[0];
  prism.triangle = {v[0], v[1], v[2]};
  prism.facet = wall.facet[t];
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
    const auto& facets = wall.edge_facets[wall.edges[t][k]];
    prism.interior_edge[e] = facets[0] >= 0 && facets[0] == facets[1];
  }
  return prism;
}

struct TriangleContact {
  std::uint32_t wall;
  int facet;
  const WallPrism* prism;
  Vec3 normal;  // from the body to the wall
  double overlap;
  int first, count;  // into Scratch::points
};

struct Scratch {
  std::vector<Vec3> prism_vertices;
  ContactPointScratch points_scratch;
  std::vector<ContactPoint> found, points;
  std::vector<TriangleContact> contacts;
  std::vector<Vec3> group_points;
  std::vector<int> seen_vertices;
};

// Adds x unless a point within `tol` is already there.
void add_unique(std::vector<Vec3>& points, const Vec3& x, double tol) {
  for (const Vec3& p : points) {
    if ((p - x).squaredNorm() <= tol * tol) return;
  }
  points.push_back(x);
}

}  // namespace

WallPrisms build_wall_prisms(const std::vector<Wall>& walls, double depth) {
  WallPrisms prisms(walls.size());
  for (std::size_t w = 0; w < walls.size(); ++w) {
    const Wall& wall = walls[w];
    std::vector<char> boundary_vertex(wall.vertices.size(), 0);
    for (std::size_t t = 0; t < wall.triangles.size(); ++t) {
      for (int k = 0; k < 3; ++k) {
        const auto& facets = wall.edge_facets[wall.edges[t][k]];
        if (facets[0] >= 0 && facets[0] == facets[1]) continue;
        boundary_vertex[wall.triangles[t][k]] = boundary_vertex[wall.triangles[t][(k + 1) % 3]] = 1;
      }
    }
    for (std::size_t t = 0; t < wall.triangles.size(); ++t)
      prisms[w].push_back(make_prism(wall, t, depth, boundary_vertex));
  }
  return prisms;
}

void collide_polyhedron_wall(World& w, const std::vector<Wall>& walls, const WallPrisms& prisms,
                             const std::vector<ShapeTemplate>& templates, const NeighbourLists& lists,
                             const ContactTable& table, const PolyhedronContact& settings, MultiContact mode,
                             double dt, const Parallelism& parallel, std::vector<Vec3>& force,
                             std::vector<Vec3>& torque, OverlapGuard& guard, PolyhedronWork& work) {
  if (w.vertex_position.empty()) return;
  const std::size_t n = w.body_count();
  const double max_fraction = guard.max_fraction();
  const bool own_vertices = settings.points.method == ContactPointMethod::kPenetratingVertices;
  std::atomic<std::int64_t> queries{0}, touching{0}, point_count{0};
  parallel.parallel_for(n, 32, [&](std::size_t begin, std::size_t end) {
    thread_local Scratch scratch;
    std::int64_t local_queries = 0, local_touching = 0, local_points = 0;
    for (std::size_t i = begin; i < end; ++i) {
      if (w.vertex_begin[i] == kNoElements) continue;
      WallSprings& springs = w.wall_springs[i];
      WallPlanes& planes = w.wall_planes[i];
      force[i] = Vec3::Zero();
      torque[i] = Vec3::Zero();
      const std::uint32_t cand_begin = lists.wall_offset[i], cand_end = lists.wall_offset[i + 1];
      if (cand_begin == cand_end && springs.count == 0 && planes.count == 0) continue;
      const ShapeTemplate& shape = templates[w.template_index[i]];
      const PolyhedronView body = polyhedron_view(w, shape, i);
      const double radius = w.radius[i];
      const Vec3 x = w.position[i];
      const WallPlanes old_planes = planes;
      planes.count = 0;
      scratch.contacts.clear();
      scratch.points.clear();
      for (std::uint32_t k = cand_begin; k < cand_end; ++k) {
        const WallTriangleRef ref = lists.wall_refs[k];
        const WallPrism& prism = prisms[ref.wall][ref.triangle];
        const Vec3& offset = w.wall_offset[ref.wall];
        const double height = prism.normal.dot(x - prism.corner - offset);
        if (height >= radius) continue;  // the body cannot reach the triangle's plane
        // In front of the plane, the prism's nearest point to the centre is on the triangle itself.
        if (height >= 0.0) {
          const Vec3 local = x - offset;
          const Vec3& p0 = prism.triangle[0];
          if ((closest_point_on_triangle(local, p0, prism.triangle[1], prism.triangle[2]).point - local)
                  .squaredNorm() >= radius * radius)
            continue;
        }
        scratch.prism_vertices.resize(prism.rest_vertices.size());
        for (std::size_t m = 0; m < prism.rest_vertices.size(); ++m)
          scratch.prism_vertices[m] = prism.rest_vertices[m] + offset;
        PolyhedronView wall_view;
        wall_view.shape = prism.shape.get();
        wall_view.position = prism.centroid + offset;
        wall_view.rotation = prism.rotation;
        wall_view.vertices = scratch.prism_vertices;
        // Warm start from the last plane, or, for a new contact, from the triangle's normal: the
        // centroid line of a body and a large wall prism says nothing about the contact.
        const std::uint64_t key = plane_key(ref.wall, ref.triangle);
        CommonPlaneWarmStart warm;
        warm.normal = -prism.normal;
        bool found = false;
        for (int s = 0; s < old_planes.count; ++s) {
          if (old_planes.items[s].key != key) continue;
          warm.normal = old_planes.items[s].normal, warm.gap = old_planes.items[s].gap, found = true;
        }
        if (!found) warm.gap = common_plane_gap(body, wall_view, warm.normal);
        const CommonPlane plane = find_common_plane(body, wall_view, settings.plane, &warm);
        ++local_queries;
        if (planes.count == kMaxWallPlanes)
          throw SimulationError("body " + std::to_string(w.id[i]) + " is near more than " +
                                std::to_string(kMaxWallPlanes) + " wall triangles");
        planes.items[planes.count++] = WallPlane{key, plane.normal, plane.gap};
        if (plane.gap >= 0.0) continue;
        find_contact_points(body, wall_view, plane, settings.points, scratch.points_scratch, scratch.found);
        const int first = static_cast<int>(scratch.points.size());
        scratch.points.insert(scratch.points.end(), scratch.found.begin(), scratch.found.end());
        scratch.contacts.push_back(TriangleContact{ref.wall, prism.facet, &prism, plane.normal, -plane.gap,
                                                   first, static_cast<int>(scratch.found.size())});
      }

      // Group the triangle contacts per facet, in the order the facets first appear.
      WallSpring old[kMaxWallContacts];
      const int old_count = springs.count;
      std::copy_n(springs.items.begin(), old_count, old);
      springs.count = 0;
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
        scratch.group_points.clear();
        scratch.seen_vertices.clear();
        for (std::size_t o = c; o < contacts.size(); ++o) {
          const TriangleContact& tc = contacts[o];
          if (tc.wall != deepest->wall || tc.facet != deepest->facet) continue;
          if (tc.normal.dot(normal) < 1.0 - 1e-9) continue;  // a ghost of the triangulation
          for (int m = tc.first; m < tc.first + tc.count; ++m) {
            const ContactPoint& pt = scratch.points[m];
            if (own_vertices) {
              if (pt.source != ContactPointSource::kVertexOfA) continue;
              if (std::find(scratch.seen_vertices.begin(), scratch.seen_vertices.end(), pt.feature_a) !=
                  scratch.seen_vertices.end())
                continue;
              scratch.seen_vertices.push_back(pt.feature_a);
              scratch.group_points.push_back(pt.position);
              continue;
            }
            if (pt.source == ContactPointSource::kVertexOfB && tc.prism->interior_vertex[pt.feature_b])
              continue;
            if (pt.source == ContactPointSource::kEdgeCrossing && tc.prism->interior_edge[pt.feature_b])
              continue;
            add_unique(scratch.group_points, pt.position, tol);
          }
        }
        if (scratch.group_points.empty()) {
          for (int m = deepest->first; m < deepest->first + deepest->count; ++m)
            scratch.group_points.push_back(scratch.points[m].position);
        }
        Vec3 point = Vec3::Zero();
        for (const Vec3& p : scratch.group_points) point += p;
        point /= static_cast<double>(scratch.group_points.size());
        ++local_touching;
        local_points += static_cast<std::int64_t>(scratch.group_points.size());
        if (deepest->overlap > max_fraction * radius) guard.report(i);

        const std::uint64_t key = facet_key(deepest->wall, deepest->facet);
        Vec3 spring = Vec3::Zero();
        for (int s = 0; s < old_count; ++s) {
          if (old[s].key == key) spring = old[s].spring;
        }
        const Vec3 rel =
            w.wall_velocity[deepest->wall] - w.velocity[i] - w.angular_velocity[i].cross(point - x);
        Vec3 f;  // on the wall
        contact_force(coeff, normal.data(), deepest->overlap, rel.data(), spring.data(), dt, f.data());
        if (mode == MultiContact::kSum) f *= static_cast<double>(scratch.group_points.size());
        if (springs.count == kMaxWallContacts)
          throw SimulationError("body " + std::to_string(w.id[i]) + " has more than " +
                                std::to_string(kMaxWallContacts) + " wall contacts");
        springs.items[springs.count++] = WallSpring{key, spring};
        f_total -= f;
        t_total += (point - x).cross(-f);
      }
      force[i] = f_total;
      torque[i] = t_total;
    }
    queries += local_queries, touching += local_touching, point_count += local_points;
  });
  work.plane_queries += queries, work.touching += touching, work.contact_points += point_count;
}

}  // namespace polydem
