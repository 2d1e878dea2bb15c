// Walls are triangle meshes with a prescribed rigid motion. Besides the triangles we keep the topology
// that sphere-wall contact needs to avoid counting one touch twice: coplanar connected triangles form a
// facet (a flat floor split into many triangles is one facet), and edges and vertices carry ids shared
// by the triangles that meet there.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "polydem/types.hpp"

namespace polydem {

// A translation that ramps linearly from zero at start_time to displacement at end_time.
struct WallMotion {
  double start_time = 0.0;           // s
  double end_time = 0.0;             // s
  Vec3 displacement = Vec3::Zero();  // m
  bool is_static() const { return displacement.isZero(0.0); }
  Vec3 offset(double t) const;
  Vec3 velocity(double t) const;
};

struct Wall {
  std::string name;
  std::vector<Vec3> vertices;  // m, at zero offset
  std::vector<std::array<int, 3>> triangles;
  std::vector<Vec3> normals;                    // unit normal per triangle, right-handed winding
  std::vector<int> facet;                       // per triangle: id of its flat connected group
  std::vector<std::array<int, 3>> edges;        // per triangle: edge ids of (v0 v1), (v1 v2), (v2 v0)
  std::vector<std::array<int, 2>> edge_facets;  // per edge: the facets meeting there (-1: none)
  std::vector<std::vector<int>> vertex_facets;  // per vertex: the facets touching it
  int edge_count = 0;
  int facet_count = 0;
  WallMotion motion;
};

// Welds vertices closer than weld_tolerance (m; numbered in order of first appearance, mesh_topology.hpp),
// drops nothing else, derives normals, facets and edge ids. Throws InputError (naming `label`) for
// degenerate triangles or non-finite coordinates.
Wall build_wall(std::string name, std::vector<Vec3> vertices, std::vector<std::array<int, 3>> triangles,
                const std::string& label, double weld_tolerance = 1e-9);

// Reads an STL or OBJ file with VTK's readers and builds a static wall from it, scaled by `scale`.
Wall read_wall_mesh(const std::string& path, std::string name, double scale = 1.0);

}  // namespace polydem
