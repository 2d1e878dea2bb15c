// A convex polyhedron template: the geometry and mass properties of one particle shape (paper §2.3),
// built once from a closed triangle mesh and shared by every body of that shape.
//
// Why polygon faces and not triangles: the common plane (paper §3) and the contact points of approach #2
// reason about faces and edges of the solid. A cube read from 12 triangles has 6 faces and 12 edges;
// keeping the 6 face diagonals as "edges" would add spurious edge-edge candidate planes and, in approach
// #2, spurious relevant edges whose projections cross inside a flat contact face. So coplanar adjacent
// triangles are merged into one convex polygon, and vertices left with fewer than three distinct faces
// (inside a merged face, or in the middle of a straight edge) are dropped.
//
// Body frame: the origin is the centre of mass and the axes are the principal axes of inertia, so the
// integrator can use a diagonal inertia. input_rotation()/input_centroid() say how the body frame sits
// in the mesh file's frame: x_file = input_rotation() * x_body + input_centroid().
#pragma once

#include <array>
#include <span>
#include <string>
#include <vector>

#include "polydem/types.hpp"

namespace polydem {

// Tolerances for reading a mesh, as fractions of the mesh's bounding-box diagonal L.
struct PolyhedronBuildOptions {
  // Vertices closer than weld_tolerance * L are one vertex (STL repeats every vertex per triangle).
  double weld_tolerance = 1e-9;
  // Distinct vertices closer than near_duplicate_tolerance * L are rejected: they are almost certainly
  // a failed weld and would make sliver faces whose normals are noise.
  double near_duplicate_tolerance = 1e-6;
  // A point within plane_tolerance * L of a plane is on it: coplanar-merge test, convexity test and
  // reflex-dihedral test. 1e-6 admits single-precision STL coordinates (about 6e-8 relative rounding).
  double plane_tolerance = 1e-6;
  // Triangles with area below area_tolerance * L^2 are degenerate.
  double area_tolerance = 1e-12;
};

struct PolyhedronFace {
  int first = 0;               // into PolyhedronShape::face_loops_ ...
  int count = 0;               // ... this many vertex indices, counter-clockwise seen from outside
  Vec3 normal = Vec3::Zero();  // outward unit normal, body frame
  double offset = 0.0;         // m: the face plane is {x : normal . x = offset}
};

struct PolyhedronEdge {
  std::array<int, 2> vertices{};  // v0, v1
  // faces[0] is the face whose loop runs v0 -> v1, faces[1] the one whose loop runs v1 -> v0; so
  // (v1 - v0) points counter-clockwise around faces[0].
  std::array<int, 2> faces{};
};

// A shape that is a parallelepiped (a cube, a box, a rhombohedron) up to `deviation`: the solid
// centre + sum t_k half_edges[k], |t_k| <= 1. The common plane uses it to prove a contact plane optimal
// without a search round (common_plane.hpp, "Parallelepiped certificate"), because its support
// function and its separating axes have closed forms.
struct Parallelepiped {
  Vec3 centre = Vec3::Zero();          // m, body frame
  std::array<Vec3, 3> half_edges{};    // m, body frame
  std::array<Vec3, 3> face_normals{};  // unit, body frame: face_normals[k] is perpendicular to
                                       //   the two half edges other than k (sign arbitrary)
  double inner_radius = 0.0;           // m: the ball of this radius about the centre is inside
  double deviation = 0.0;              // m: largest distance of a vertex from its corner
  double min_sine = 0.0;               // smallest sine of the angle between two half edges (1: a box)
};

// Mass properties in the body frame for a given density.
struct PolyhedronMass {
  double mass = 0.0;                      // kg
  Vec3 principal_inertia = Vec3::Zero();  // kg m^2, about the centre of mass along the body axes
};

class PolyhedronShape {
 public:
  // Builds from a triangle soup in the file's frame (m). `label` names the source in error messages
  // (a path, or a description for programmatic meshes). Throws InputError naming the label and the
  // first offending triangle, edge or vertex (0-based; triangles as given, or as fan-triangulated by
  // read(); vertices after welding, numbered in order of first appearance, so equal to the file's
  // numbers minus one when the file has no repeated vertices) for: non-finite coordinates, bad indices,
  // degenerate (zero-area) triangles, near-duplicate vertices, unused vertices, open meshes (an edge with one
  // triangle), non-manifold edges (more than two triangles), inconsistent winding, inside-out meshes
  // (negative volume), reflex dihedrals, vertices outside a face plane, and surfaces that are not one
  // sphere-like shell (Euler characteristic != 2).
  static PolyhedronShape from_triangles(const std::vector<Vec3>& vertices,
                                        const std::vector<std::array<int, 3>>& triangles,
                                        const std::string& label, const PolyhedronBuildOptions& options = {});

  // Reads an OBJ or STL file with VTK's readers, multiplies coordinates by `scale` and builds the shape.
  // Polygons with more than three corners are fan-triangulated (they must then be convex and planar,
  // which the convexity checks enforce).
  static PolyhedronShape read(const std::string& path, double scale = 1.0,
                              const PolyhedronBuildOptions& options = {});

  // Geometry, body frame.
  const std::vector<Vec3>& vertices() const { return vertices_; }
  const std::vector<PolyhedronFace>& faces() const { return faces_; }
  const std::vector<PolyhedronEdge>& edges() const { return edges_; }
  std::span<const int> face_loop(int f) const {
    return {face_loops_.data() + faces_[f].first, static_cast<std::size_t>(faces_[f].count)};
  }
  std::span<const int> vertex_edges(int v) const { return row(vertex_edges_, v); }
  std::span<const int> vertex_faces(int v) const { return row(vertex_faces_, v); }
  std::span<const int> vertex_neighbours(int v) const { return row(vertex_neighbours_, v); }
  int vertex_count() const { return static_cast<int>(vertices_.size()); }
  int face_count() const { return static_cast<int>(faces_.size()); }
  int edge_count() const { return static_cast<int>(edges_.size()); }
  // How many triangles the input had after welding (the paper counts shapes by triangles).
  int triangle_count() const { return triangle_count_; }

  // Largest |x| over the vertices (m): the bounding sphere about the centre of mass.
  double bounding_radius() const { return bounding_radius_; }
  // Largest distance of a face's corner from that face's plane (m): 0 up to rounding for exact meshes,
  // at most plane_tolerance * L for merged faces of a single-precision mesh. Whoever treats the face
  // planes as the solid's boundary allows this much.
  double face_flatness() const { return face_flatness_; }
  // The parallelepiped this shape is, within 1e-9 of its bounding radius (8 vertices, 6 faces, 12 edges
  // whose vertices are its corners); null for any other shape.
  const Parallelepiped* parallelepiped() const { return is_parallelepiped_ ? &parallelepiped_ : nullptr; }
  double volume() const { return volume_; }  // m^3
  // Principal second moments of volume, i.e. the inertia for unit density (m^5), ascending.
  const Vec3& unit_principal_inertia() const { return unit_principal_inertia_; }
  PolyhedronMass mass_properties(double density) const {
    return {density * volume_, density * unit_principal_inertia_};
  }
  // The body frame in the file's frame: x_file = input_rotation() * x_body + input_centroid().
  // input_rotation() is a proper rotation (det +1).
  const Mat3& input_rotation() const { return input_rotation_; }
  const Vec3& input_centroid() const { return input_centroid_; }
  const std::string& label() const { return label_; }

 private:
  PolyhedronShape() = default;
  // The phases of from_triangles that fill the shape (polyhedron_shape.cpp).
  void keep_corners(const std::vector<Vec3>& vertices, std::vector<std::vector<int>>& loops);
  void build_faces(const std::vector<std::vector<int>>& loops, const std::vector<int>& loop_triangle,
                   const std::string& where, double plane_tolerance);
  void build_adjacency();
  void find_parallelepiped();
  struct Csr {
    std::vector<int> offsets;  // size n + 1
    std::vector<int> items;
  };
  static std::span<const int> row(const Csr& c, int i) {
    return {c.items.data() + c.offsets[i], static_cast<std::size_t>(c.offsets[i + 1] - c.offsets[i])};
  }

  std::string label_;
  std::vector<Vec3> vertices_;
  std::vector<PolyhedronFace> faces_;
  std::vector<int> face_loops_;
  std::vector<PolyhedronEdge> edges_;
  Csr vertex_edges_, vertex_faces_, vertex_neighbours_;
  int triangle_count_ = 0;
  double bounding_radius_ = 0.0;
  double face_flatness_ = 0.0;
  Parallelepiped parallelepiped_;
  bool is_parallelepiped_ = false;
  double volume_ = 0.0;
  Vec3 unit_principal_inertia_ = Vec3::Zero();
  Mat3 input_rotation_ = Mat3::Identity();
  Vec3 input_centroid_ = Vec3::Zero();
};

}  // namespace polydem
