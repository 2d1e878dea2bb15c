#include "polydem/wall_mesh.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "polydem/error.hpp"
#include "polydem/mesh_file.hpp"
#include "polydem/mesh_topology.hpp"

namespace polydem {

Vec3 WallMotion::offset(double t) const {
  if (is_static() || t <= start_time) return Vec3::Zero();
  if (t >= end_time) return displacement;
  return displacement * ((t - start_time) / (end_time - start_time));
}

Vec3 WallMotion::velocity(double t) const {
  if (is_static() || t < start_time || t >= end_time) return Vec3::Zero();
  return displacement / (end_time - start_time);
}

Wall build_wall(std::string name, std::vector<Vec3> vertices, std::vector<std::array<int, 3>> triangles,
                const std::string& label, double weld_tolerance) {
  for (const Vec3& v : vertices) {
    if (!v.allFinite()) throw InputError(label + ": mesh has a non-finite vertex coordinate");
  }
  WeldedVertices welded = weld_vertices(vertices, weld_tolerance);
  Wall wall;
  wall.name = std::move(name);
  wall.vertices = std::move(welded.vertices);
  for (std::size_t t = 0; t < triangles.size(); ++t) {
    std::array<int, 3> tri = triangles[t];
    for (int& v : tri) {
      if (v < 0 || v >= static_cast<int>(welded.remap.size()))
        throw InputError(label + ": triangle " + std::to_string(t) + " refers to a missing vertex");
      v = welded.remap[v];
    }
    const Vec3 n =
        (wall.vertices[tri[1]] - wall.vertices[tri[0]]).cross(wall.vertices[tri[2]] - wall.vertices[tri[0]]);
    const double scale = std::max({(wall.vertices[tri[1]] - wall.vertices[tri[0]]).squaredNorm(),
                                   (wall.vertices[tri[2]] - wall.vertices[tri[0]]).squaredNorm(), 1e-300});
    if (n.norm() <= 1e-12 * scale)
      throw InputError(label + ": triangle " + std::to_string(t) + " is degenerate (zero area)");
    wall.triangles.push_back(tri);
    wall.normals.push_back(n.normalized());
  }

  const TriangleEdges edges = triangle_edges(wall.triangles);
  wall.edges = edges.of_triangle;
  wall.edge_count = edges.count();

  // Facets: triangles that share an edge and lie in the same plane.
  DisjointSets sets(static_cast<int>(wall.triangles.size()));
  for (const auto& uses : edges.uses) {
    for (std::size_t a = 0; a < uses.size(); ++a) {
      for (std::size_t b = a + 1; b < uses.size(); ++b) {
        if (wall.normals[uses[a].triangle].dot(wall.normals[uses[b].triangle]) > 1.0 - 1e-10)
          sets.unite(uses[a].triangle, uses[b].triangle);
      }
    }
  }
  wall.facet = sets.labels();
  wall.facet_count = wall.facet.empty() ? 0 : *std::max_element(wall.facet.begin(), wall.facet.end()) + 1;

  wall.edge_facets.assign(edges.uses.size(), {-1, -1});
  for (std::size_t e = 0; e < edges.uses.size(); ++e) {
    for (const EdgeUse& use : edges.uses[e]) {
      auto& ef = wall.edge_facets[e];
      const int f = wall.facet[use.triangle];
      if (ef[0] == f || ef[1] == f) continue;
      (ef[0] < 0 ? ef[0] : ef[1]) = f;
    }
  }
  wall.vertex_facets.assign(wall.vertices.size(), {});
  for (std::size_t t = 0; t < wall.triangles.size(); ++t) {
    for (int v : wall.triangles[t]) {
      auto& vf = wall.vertex_facets[v];
      if (std::find(vf.begin(), vf.end(), wall.facet[t]) == vf.end()) vf.push_back(wall.facet[t]);
    }
  }
  return wall;
}

Wall read_wall_mesh(const std::string& path, std::string name, double scale) {
  TriangleMesh mesh = read_triangle_mesh(path, scale);
  const double weld = 1e-9 * std::max(1.0, scale);
  return build_wall(std::move(name), std::move(mesh.vertices), std::move(mesh.triangles), path, weld);
}

}  // namespace polydem
