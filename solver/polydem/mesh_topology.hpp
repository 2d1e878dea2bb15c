// Mesh topology shared by the two mesh consumers: polyhedron templates (polyhedron_shape.cpp) and walls
// (wall_mesh.cpp). Both weld the vertices of a triangle soup (STL repeats every vertex per triangle),
// number its undirected edges, and join triangles across shared edges into flat groups (polygon faces of
// a polyhedron, facets of a wall). Numbering is by first appearance in the input throughout, so a mesh
// without repeated vertices keeps its own vertex numbers (error messages then quote the file's numbers
// minus one) and the result does not depend on how a sort or a hash breaks ties.
#pragma once

#include <array>
#include <vector>

#include "polydem/types.hpp"

namespace polydem {

// Union-find over items 0 .. n-1.
class DisjointSets {
 public:
  explicit DisjointSets(int n);
  int find(int i);
  void unite(int a, int b);
  // Per item, its set's number, sets numbered in the order their first item appears.
  std::vector<int> labels();

 private:
  std::vector<int> parent_;
};

struct WeldedVertices {
  std::vector<Vec3> vertices;  // one per set of input vertices within the tolerance (transitively)
  std::vector<int> remap;      // input vertex -> welded vertex
};
// Vertices closer than `tolerance` (m) are one, represented by the lowest input index of their set and
// numbered in order of first appearance. A sweep in x order keeps it O(n log n) plus the close pairs.
WeldedVertices weld_vertices(const std::vector<Vec3>& vertices, double tolerance);

// One use of an undirected edge by a triangle.
struct EdgeUse {
  int triangle;
  bool forward;  // the triangle runs the edge from its lower to its higher vertex
};

// The undirected edges of a triangle list, numbered in order of first use.
struct TriangleEdges {
  std::vector<std::array<int, 3>> of_triangle;  // ids of the edges (v0 v1), (v1 v2), (v2 v0)
  std::vector<std::array<int, 2>> vertices;     // per edge: lower, higher vertex
  std::vector<std::vector<EdgeUse>> uses;       // per edge, in triangle order
  int count() const { return static_cast<int>(vertices.size()); }
  // Edge ids ordered by (lower, higher) vertex: the order checks report the first offender in.
  std::vector<int> by_vertices() const;
};
TriangleEdges triangle_edges(const std::vector<std::array<int, 3>>& triangles);

}  // namespace polydem
