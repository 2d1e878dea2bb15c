#include "polydem/wall_prism.hpp"

#include <algorithm>
#include <limits>
#include <string>

#include "polydem/error.hpp"

namespace polydem {

namespace {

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
  for (int k = 0; k < 3; ++k) prism.edge_inward[k] = n.cross(v[(k + 1) % 3] - v[k]).normalized();
  prism.depth = depth;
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

}  // namespace

double ball_under(const WallPrism& prism, const Vec3& offset, const Vec3& x, Vec3& centre) {
  const Vec3 local = x - offset;
  const double half = 0.5 * prism.depth;
  const Vec3 c = local - (prism.normal.dot(local - prism.triangle[0]) + half) * prism.normal;
  double r = half;
  for (int k = 0; k < 3; ++k) r = std::min(r, prism.edge_inward[k].dot(c - prism.triangle[k]));
  centre = c + offset;
  // A hair smaller than the room there, so that rounding cannot put the ball outside the prism.
  return r - 1e-9 * half;
}

WallPrisms build_wall_prisms(const std::vector<Wall>& walls, double depth) {
  WallPrisms prisms(walls.size());
  for (std::size_t w = 0; w < walls.size(); ++w) {
    const Wall& wall = walls[w];
    // Point-spring keys hold the triangle in 18 bits (polyhedron_patch.hpp).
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

}  // namespace polydem
