#include "polydem/wall_mesh.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <numeric>

#include "polydem/error.hpp"
#include "polydem/mesh_file.hpp"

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

namespace {

int find_root(std::vector<int>& parent, int i) {
  while (parent[i] != i) i = parent[i] = parent[parent[i]];
  return i;
}

}  // namespace

Wall build_wall(std::string name, std::vector<Vec3> vertices, std::vector<std::array<int, 3>> triangles,
                const std::string& label, double weld_tolerance) {
  for (const Vec3& v : vertices) {
    if (!v.allFinite()) throw InputError(label + ": mesh has a non-finite vertex coordinate");
  }
  // Weld by sorting on x so the pass is O(n log n) for the meshes we read (STL repeats every vertex).
  std::vector<int> order(vertices.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int a, int b) { return vertices[a].x() < vertices[b].x(); });
  std::vector<int> remap(vertices.size(), -1);
  std::vector<Vec3> welded;
  for (std::size_t k = 0; k < order.size(); ++k) {
    const int i = order[k];
    if (remap[i] >= 0) continue;
    remap[i] = static_cast<int>(welded.size());
    for (std::size_t m = k + 1; m < order.size(); ++m) {
      const int j = order[m];
      if (vertices[j].x() - vertices[i].x() > weld_tolerance) break;
      if (remap[j] < 0 && (vertices[j] - vertices[i]).norm() <= weld_tolerance) remap[j] = remap[i];
    }
    welded.push_back(vertices[i]);
  }

  Wall wall;
  wall.name = std::move(name);
  wall.vertices = std::move(welded);
  for (std::size_t t = 0; t < triangles.size(); ++t) {
    std::array<int, 3> tri = triangles[t];
    for (int& v : tri) {
      if (v < 0 || v >= static_cast<int>(remap.size()))
        throw InputError(label + ": triangle " + std::to_string(t) + " refers to a missing vertex");
      v = remap[v];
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

  // Edge ids: one per unordered vertex pair.
  std::map<std::pair<int, int>, int> edge_ids;
  std::vector<std::vector<int>> edge_triangles;
  for (std::size_t t = 0; t < wall.triangles.size(); ++t) {
    std::array<int, 3> ids{};
    for (int k = 0; k < 3; ++k) {
      int a = wall.triangles[t][k], b = wall.triangles[t][(k + 1) % 3];
      if (a > b) std::swap(a, b);
      auto [it, inserted] = edge_ids.try_emplace({a, b}, static_cast<int>(edge_triangles.size()));
      if (inserted) edge_triangles.emplace_back();
      edge_triangles[it->second].push_back(static_cast<int>(t));
      ids[k] = it->second;
    }
    wall.edges.push_back(ids);
  }
  wall.edge_count = static_cast<int>(edge_triangles.size());

  // Facets: union triangles that share an edge and lie in the same plane.
  std::vector<int> parent(wall.triangles.size());
  std::iota(parent.begin(), parent.end(), 0);
  for (const auto& tris : edge_triangles) {
    for (std::size_t a = 0; a < tris.size(); ++a) {
      for (std::size_t b = a + 1; b < tris.size(); ++b) {
        const Vec3& na = wall.normals[tris[a]];
        const Vec3& nb = wall.normals[tris[b]];
        if (na.dot(nb) > 1.0 - 1e-10) parent[find_root(parent, tris[a])] = find_root(parent, tris[b]);
      }
    }
  }
  std::map<int, int> facet_ids;
  for (std::size_t t = 0; t < wall.triangles.size(); ++t) {
    auto [it, inserted] =
        facet_ids.try_emplace(find_root(parent, static_cast<int>(t)), static_cast<int>(facet_ids.size()));
    wall.facet.push_back(it->second);
  }
  wall.facet_count = static_cast<int>(facet_ids.size());

  wall.edge_facets.assign(edge_triangles.size(), {-1, -1});
  for (std::size_t e = 0; e < edge_triangles.size(); ++e) {
    for (int t : edge_triangles[e]) {
      auto& ef = wall.edge_facets[e];
      const int f = wall.facet[t];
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
