#include "polydem/polyhedron_shape.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <numeric>
#include <sstream>

#include "polydem/error.hpp"
#include "polydem/mesh_file.hpp"
#include "polydem/mesh_topology.hpp"

namespace polydem {

namespace {

using Triangle = std::array<int, 3>;

std::string num(double x) {
  std::ostringstream s;
  s.precision(6);
  s << x;
  return s.str();
}

// Builds compressed rows from (row, item) pairs, keeping first-seen order and dropping repeats.
template <class Rows>
void fill_csr(int n, const Rows& rows, std::vector<int>& offsets, std::vector<int>& items) {
  offsets.assign(n + 1, 0);
  items.clear();
  for (int i = 0; i < n; ++i) {
    for (int x : rows[i]) {
      if (std::find(items.begin() + offsets[i], items.end(), x) == items.end()) items.push_back(x);
    }
    offsets[i + 1] = static_cast<int>(items.size());
  }
}

// The tolerances of one mesh, in metres (PolyhedronBuildOptions scaled by the bounding-box diagonal).
struct Tolerances {
  double weld, near_duplicate, plane, area;
};

// The welded mesh the checks and the faces are built on.
struct Mesh {
  std::vector<Vec3> vertices;
  std::vector<Triangle> triangles;
  std::vector<Vec3> normals;  // unit, per triangle
  TriangleEdges edges;
};

// Phase 1: the input as given: enough triangles, finite coordinates, valid indices, a size.
Tolerances check_input(const std::vector<Vec3>& vertices, const std::vector<Triangle>& triangles,
                       const std::string& where, const PolyhedronBuildOptions& options) {
  if (triangles.size() < 4) throw InputError(where + "a closed polyhedron needs at least 4 triangles");
  for (std::size_t i = 0; i < vertices.size(); ++i) {
    if (!vertices[i].allFinite())
      throw InputError(where + "vertex " + std::to_string(i) + " has a non-finite coordinate");
  }
  for (std::size_t t = 0; t < triangles.size(); ++t) {
    for (int v : triangles[t]) {
      if (v < 0 || v >= static_cast<int>(vertices.size()))
        throw InputError(where + "triangle " + std::to_string(t) + " refers to missing vertex " +
                         std::to_string(v));
    }
  }
  Vec3 lo = vertices[0], hi = vertices[0];
  for (const Vec3& v : vertices) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  const double size = (hi - lo).norm();
  if (!(size > 0.0)) throw InputError(where + "all vertices coincide");
  return {options.weld_tolerance * size, options.near_duplicate_tolerance * size,
          options.plane_tolerance * size, options.area_tolerance * size * size};
}

// Phase 2: weld (mesh_topology.hpp), then no near-duplicates beyond the weld, no degenerate or unused
// triangle or vertex.
Mesh weld(const std::vector<Vec3>& input_vertices, const std::vector<Triangle>& input_triangles,
          const std::string& where, const Tolerances& tol) {
  WeldedVertices welded = weld_vertices(input_vertices, tol.weld);
  Mesh m;
  m.vertices = std::move(welded.vertices);
  const std::vector<Vec3>& verts = m.vertices;
  std::vector<int> by_x(verts.size());
  std::iota(by_x.begin(), by_x.end(), 0);
  std::sort(by_x.begin(), by_x.end(), [&](int a, int b) { return verts[a].x() < verts[b].x(); });
  for (std::size_t k = 0; k < by_x.size(); ++k) {
    for (std::size_t n = k + 1; n < by_x.size(); ++n) {
      const int i = by_x[k], j = by_x[n];
      if (verts[j].x() - verts[i].x() > tol.near_duplicate) break;
      const double d = (verts[j] - verts[i]).norm();
      if (d <= tol.near_duplicate)
        throw InputError(where + "vertices " + std::to_string(std::min(i, j)) + " and " +
                         std::to_string(std::max(i, j)) + " (after welding) are " + num(d) +
                         " m apart: a near-duplicate beyond the weld tolerance " + num(tol.weld) + " m");
    }
  }
  m.triangles.resize(input_triangles.size());
  m.normals.resize(input_triangles.size());
  for (std::size_t t = 0; t < m.triangles.size(); ++t) {
    Triangle& tri = m.triangles[t];
    for (int k = 0; k < 3; ++k) tri[k] = welded.remap[input_triangles[t][k]];
    const Vec3 n = (verts[tri[1]] - verts[tri[0]]).cross(verts[tri[2]] - verts[tri[0]]);
    if (tri[0] == tri[1] || tri[1] == tri[2] || tri[0] == tri[2] || 0.5 * n.norm() <= tol.area)
      throw InputError(where + "triangle " + std::to_string(t) + " is degenerate (zero area)");
    m.normals[t] = n.normalized();
  }
  std::vector<char> used(verts.size(), 0);
  for (const Triangle& t : m.triangles)
    for (int v : t) used[v] = 1;
  for (std::size_t v = 0; v < verts.size(); ++v) {
    if (!used[v]) throw InputError(where + "vertex " + std::to_string(v) + " is not used by any triangle");
  }
  m.edges = triangle_edges(m.triangles);
  return m;
}

// Phase 3: a closed oriented 2-manifold of sphere topology: every edge used exactly twice, once in each
// direction, and V - E + F = 2.
void check_closed_shell(const Mesh& m, const std::string& where) {
  for (std::size_t t = 0; t < m.triangles.size(); ++t) {
    for (int k = 0; k < 3; ++k) {
      const int e = m.edges.of_triangle[t][k];
      const auto& uses = m.edges.uses[e];
      const std::string edge =
          "edge " + std::to_string(m.edges.vertices[e][0]) + "-" + std::to_string(m.edges.vertices[e][1]);
      if (uses.size() == 1)
        throw InputError(where + "open mesh: " + edge + " of triangle " + std::to_string(t) +
                         " is a boundary edge (it belongs to no other triangle)");
      if (uses.size() > 2)
        throw InputError(where + "non-manifold: " + edge + " is shared by " + std::to_string(uses.size()) +
                         " triangles (first: " + std::to_string(uses[0].triangle) + ")");
      if (uses[0].forward == uses[1].forward)
        throw InputError(where + "inconsistent winding: triangles " + std::to_string(uses[0].triangle) +
                         " and " + std::to_string(uses[1].triangle) + " run " + edge + " the same way");
    }
  }
  const int euler =
      static_cast<int>(m.vertices.size()) - m.edges.count() + static_cast<int>(m.triangles.size());
  if (euler != 2)
    throw InputError(where + "the surface is not one closed sphere-like shell (V - E + F = " +
                     std::to_string(euler) + ", expected 2)");
}

struct VolumeIntegrals {
  Vec3 ref = Vec3::Zero();  // m, the reference point the moments are about
  double volume = 0.0;      // m^3
  Vec3 first = Vec3::Zero();
  Mat3 second = Mat3::Zero();
};

// Phase 4: mass properties by the divergence theorem: the solid is the signed sum of the tetrahedra (r, a,
// b, c) over the outward triangles (a, b, c), with r a reference point inside the bounding box to limit
// cancellation. Per tetrahedron with corners 0, a, b, c (relative to r) and D = a . (b x c):
//   volume D/6,  first moment D/24 (a + b + c),
//   second moment  int x x^T dV = D/120 (a a^T + b b^T + c c^T + s s^T),  s = a + b + c
// (Tonon, J. Math. Stat. 1 (2004) 8-11, eq. for the canonical tetrahedron; the same closed form underlies
// Mirtich 1996 and Eberly's "Polyhedral mass properties"). A non-positive volume is an inside-out mesh.
VolumeIntegrals integrate_volume(const Mesh& m, const std::string& where) {
  VolumeIntegrals v;
  for (const Vec3& x : m.vertices) v.ref += x;
  v.ref /= static_cast<double>(m.vertices.size());
  for (const Triangle& t : m.triangles) {
    const Vec3 a = m.vertices[t[0]] - v.ref, b = m.vertices[t[1]] - v.ref, c = m.vertices[t[2]] - v.ref;
    const double d = a.dot(b.cross(c));
    const Vec3 s = a + b + c;
    v.volume += d / 6.0;
    v.first += (d / 24.0) * s;
    v.second += (d / 120.0) * (a * a.transpose() + b * b.transpose() + c * c.transpose() + s * s.transpose());
  }
  if (!(v.volume > 0.0))
    throw InputError(where + "inside-out mesh: signed volume " + num(v.volume) +
                     " m^3 <= 0 (triangles must be counter-clockwise seen from outside)");
  return v;
}

double plane_distance(const Mesh& m, int t, int v) {
  return m.normals[t].dot(m.vertices[v] - m.vertices[m.triangles[t][0]]);
}

// The vertex of triangle t that is on neither end of edge e.
int far_vertex(const Mesh& m, int t, int e) {
  for (int v : m.triangles[t])
    if (v != m.edges.vertices[e][0] && v != m.edges.vertices[e][1]) return v;
  return -1;
}

// Phase 5: convexity: locally no reflex dihedral, then globally no vertex outside any triangle plane (a
// locally convex closed surface can still wind around twice; the global test rules that out).
void check_convex(const Mesh& m, const std::vector<int>& edge_order, const std::string& where,
                  double plane_tol) {
  for (int e : edge_order) {
    const int t0 = m.edges.uses[e][0].triangle, t1 = m.edges.uses[e][1].triangle;
    const double d = plane_distance(m, t0, far_vertex(m, t1, e));
    if (d > plane_tol)
      throw InputError(where + "non-convex: reflex dihedral at edge " +
                       std::to_string(m.edges.vertices[e][0]) + "-" + std::to_string(m.edges.vertices[e][1]) +
                       " between triangles " + std::to_string(t0) + " and " + std::to_string(t1));
  }
  for (std::size_t t = 0; t < m.triangles.size(); ++t) {
    for (std::size_t v = 0; v < m.vertices.size(); ++v) {
      const double d = plane_distance(m, static_cast<int>(t), static_cast<int>(v));
      if (d > plane_tol)
        throw InputError(where + "non-convex: vertex " + std::to_string(v) + " lies " + num(d) +
                         " m outside the plane of triangle " + std::to_string(t));
    }
  }
}

// Phase 6: coplanar neighbours merged (see the header for why; both far vertices must lie on the other
// plane), and each group's boundary loop: its directed edges whose reverse is not in the group, chained.
// Returns the loops (in group order) and each loop's first triangle (for messages).
std::vector<std::vector<int>> coplanar_loops(const Mesh& m, const std::vector<int>& edge_order,
                                             const std::string& where, double plane_tol,
                                             std::vector<int>& first_triangle) {
  DisjointSets sets(static_cast<int>(m.triangles.size()));
  for (int e : edge_order) {
    const int t0 = m.edges.uses[e][0].triangle, t1 = m.edges.uses[e][1].triangle;
    if (std::abs(plane_distance(m, t0, far_vertex(m, t1, e))) <= plane_tol &&
        std::abs(plane_distance(m, t1, far_vertex(m, t0, e))) <= plane_tol)
      sets.unite(t0, t1);
  }
  const std::vector<int> group_of_tri = sets.labels();
  std::vector<std::vector<int>> groups;
  for (std::size_t t = 0; t < m.triangles.size(); ++t) {
    if (group_of_tri[t] == static_cast<int>(groups.size())) groups.emplace_back();
    groups[group_of_tri[t]].push_back(static_cast<int>(t));
  }
  std::vector<std::vector<int>> loops;
  first_triangle.clear();
  for (std::size_t g = 0; g < groups.size(); ++g) {
    std::map<int, int> next;
    for (int t : groups[g]) {
      for (int k = 0; k < 3; ++k) {
        const int a = m.triangles[t][k], b = m.triangles[t][(k + 1) % 3];
        const auto& uses = m.edges.uses[m.edges.of_triangle[t][k]];
        const int other = uses[0].triangle == t ? uses[1].triangle : uses[0].triangle;
        if (group_of_tri[other] != static_cast<int>(g)) next[a] = b;
      }
    }
    std::vector<int> loop{next.begin()->first};
    while (true) {
      const int n = next.at(loop.back());
      if (n == loop.front()) break;
      loop.push_back(n);
      if (loop.size() > next.size())
        throw InputError(where + "the coplanar triangles around triangle " + std::to_string(groups[g][0]) +
                         " do not form a simple polygon");
    }
    if (loop.size() != next.size())
      throw InputError(where + "the coplanar triangles around triangle " + std::to_string(groups[g][0]) +
                       " do not form a simple polygon");
    loops.push_back(std::move(loop));
    first_triangle.push_back(groups[g][0]);
  }
  return loops;
}

// Centre of mass and principal axes of the integrals: the rotation from the body frame to the mesh frame
// and the principal moments (per unit density).
void principal_frame(const VolumeIntegrals& v, Mat3& rot, Vec3& moments) {
  const Vec3 com_rel = v.first / v.volume;
  const Mat3 central = v.second - v.volume * com_rel * com_rel.transpose();
  const Mat3 inertia = central.trace() * Mat3::Identity() - central;
  rot = Mat3::Identity();
  moments = inertia.diagonal();
  const double off = std::max({std::abs(inertia(0, 1)), std::abs(inertia(0, 2)), std::abs(inertia(1, 2))});
  // Already principal (a cube or a UV sphere as generated): keep the file's axes rather than whatever
  // basis an eigen-solver picks inside a degenerate eigenspace.
  if (off > 1e-12 * inertia.trace()) {
    Eigen::SelfAdjointEigenSolver<Mat3> eig(inertia);
    rot = eig.eigenvectors();
    moments = eig.eigenvalues();
    // Deterministic signs: each axis has a positive largest component, and the frame is right-handed.
    for (int k = 0; k < 3; ++k) {
      Eigen::Index i = 0;
      rot.col(k).cwiseAbs().maxCoeff(&i);
      if (rot(i, k) < 0.0) rot.col(k) = -rot.col(k);
    }
    if (rot.determinant() < 0.0) rot.col(2) = -rot.col(2);
  }
}

}  // namespace

PolyhedronShape PolyhedronShape::from_triangles(const std::vector<Vec3>& input_vertices,
                                                const std::vector<std::array<int, 3>>& input_triangles,
                                                const std::string& label,
                                                const PolyhedronBuildOptions& options) {
  const std::string where = label + ": ";
  const Tolerances tol = check_input(input_vertices, input_triangles, where, options);
  const Mesh mesh = weld(input_vertices, input_triangles, where, tol);
  check_closed_shell(mesh, where);
  const VolumeIntegrals integrals = integrate_volume(mesh, where);
  const std::vector<int> edge_order = mesh.edges.by_vertices();
  check_convex(mesh, edge_order, where, tol.plane);
  std::vector<int> loop_triangle;
  std::vector<std::vector<int>> loops = coplanar_loops(mesh, edge_order, where, tol.plane, loop_triangle);

  PolyhedronShape shape;
  shape.label_ = label;
  shape.triangle_count_ = static_cast<int>(mesh.triangles.size());
  shape.keep_corners(mesh.vertices, loops);
  Mat3 rot;
  Vec3 moments;
  principal_frame(integrals, rot, moments);
  shape.volume_ = integrals.volume;
  shape.unit_principal_inertia_ = moments;
  shape.input_rotation_ = rot;
  shape.input_centroid_ = integrals.ref + integrals.first / integrals.volume;
  for (Vec3& v : shape.vertices_) v = rot.transpose() * (v - shape.input_centroid_);
  shape.bounding_radius_ = 0.0;
  for (const Vec3& v : shape.vertices_) shape.bounding_radius_ = std::max(shape.bounding_radius_, v.norm());
  shape.build_faces(loops, loop_triangle, where, tol.plane);
  shape.build_adjacency();
  shape.find_parallelepiped();
  return shape;
}

// A polytope vertex touches at least three faces; vertices on fewer lie inside a face or on a straight edge
// and carry no geometry of their own. Keeps the others (in order) and renumbers the loops.
void PolyhedronShape::keep_corners(const std::vector<Vec3>& verts, std::vector<std::vector<int>>& loops) {
  std::vector<int> face_touches(verts.size(), 0);
  for (const auto& loop : loops)
    for (int v : loop) ++face_touches[v];
  std::vector<int> new_index(verts.size(), -1);
  for (std::size_t v = 0; v < verts.size(); ++v) {
    if (face_touches[v] >= 3) {
      new_index[v] = static_cast<int>(vertices_.size());
      vertices_.push_back(verts[v]);
    }
  }
  for (auto& loop : loops) {
    std::vector<int> kept;
    for (int v : loop)
      if (new_index[v] >= 0) kept.push_back(new_index[v]);
    loop = std::move(kept);
  }
}

// Faces from the loops (body frame): Newell's normal of the loop (exact for a planar polygon, averaging for a
// merged one), offset as the mean over its corners.
void PolyhedronShape::build_faces(const std::vector<std::vector<int>>& loops,
                                  const std::vector<int>& loop_triangle, const std::string& where,
                                  double plane_tol) {
  for (std::size_t l = 0; l < loops.size(); ++l) {
    const auto& loop = loops[l];
    if (loop.size() < 3)
      throw InputError(where +
                       "a face collapsed to fewer than three corners after merging coplanar triangles");
    PolyhedronFace f;
    f.first = static_cast<int>(face_loops_.size());
    f.count = static_cast<int>(loop.size());
    Vec3 n = Vec3::Zero();
    for (std::size_t k = 0; k < loop.size(); ++k)
      n += vertices_[loop[k]].cross(vertices_[loop[(k + 1) % loop.size()]]);
    f.normal = n.normalized();
    f.offset = 0.0;
    for (int v : loop) f.offset += f.normal.dot(vertices_[v]);
    f.offset /= static_cast<double>(loop.size());
    for (int v : loop) {
      const double off_plane = std::abs(f.normal.dot(vertices_[v]) - f.offset);
      if (off_plane > plane_tol)
        throw InputError(where + "the coplanar triangles around triangle " +
                         std::to_string(loop_triangle[l]) +
                         " are not flat within the plane tolerance after merging");
      face_flatness_ = std::max(face_flatness_, off_plane);
    }
    face_loops_.insert(face_loops_.end(), loop.begin(), loop.end());
    faces_.push_back(f);
  }
}

// Edges from the loops, each undirected edge once, faces[0] running v0 -> v1; then the vertex rows.
void PolyhedronShape::build_adjacency() {
  std::map<std::pair<int, int>, int> edge_id;
  for (int f = 0; f < face_count(); ++f) {
    const auto loop = face_loop(f);
    for (std::size_t k = 0; k < loop.size(); ++k) {
      const int a = loop[k], b = loop[(k + 1) % loop.size()];
      auto it = edge_id.find({b, a});
      if (it != edge_id.end()) {
        edges_[it->second].faces[1] = f;
      } else {
        edge_id[{a, b}] = static_cast<int>(edges_.size());
        edges_.push_back({{a, b}, {f, -1}});
      }
    }
  }
  const int n = vertex_count();
  std::vector<std::vector<int>> v_edges(n), v_faces(n), v_neigh(n);
  for (int e = 0; e < edge_count(); ++e) {
    const auto [a, b] = edges_[e].vertices;
    v_edges[a].push_back(e);
    v_edges[b].push_back(e);
    v_neigh[a].push_back(b);
    v_neigh[b].push_back(a);
  }
  for (int f = 0; f < face_count(); ++f)
    for (int v : face_loop(f)) v_faces[v].push_back(f);
  fill_csr(n, v_edges, vertex_edges_.offsets, vertex_edges_.items);
  fill_csr(n, v_faces, vertex_faces_.offsets, vertex_faces_.items);
  fill_csr(n, v_neigh, vertex_neighbours_.offsets, vertex_neighbours_.items);
}

// A vertex and its three neighbours span the candidate: half_edges from the corner's edges, the centre
// at the corner plus all three. Every vertex must then be near a distinct corner centre + sum s_k
// half_edges[k] (s_k = +-1), the signs read from its coordinates in the half-edge basis.
void PolyhedronShape::find_parallelepiped() {
  is_parallelepiped_ = false;
  if (vertex_count() != 8 || face_count() != 6 || edge_count() != 12) return;
  const auto first = vertex_neighbours(0);
  if (first.size() != 3) return;
  Parallelepiped p;
  Vec3 sum = Vec3::Zero();
  for (int k = 0; k < 3; ++k) {
    p.half_edges[k] = 0.5 * (vertices_[first[k]] - vertices_[0]);
    sum += p.half_edges[k];
  }
  p.centre = vertices_[0] + sum;
  Mat3 basis;
  for (int k = 0; k < 3; ++k) basis.col(k) = p.half_edges[k];
  if (!(std::abs(basis.determinant()) > 1e-6 * std::pow(bounding_radius_, 3))) return;
  const Mat3 to_basis = basis.inverse();
  int seen = 0;
  for (const Vec3& v : vertices_) {
    const Vec3 t = to_basis * (v - p.centre);
    Vec3 corner = p.centre;
    int pattern = 0;
    for (int k = 0; k < 3; ++k) {
      const double s = t[k] >= 0.0 ? 1.0 : -1.0;
      corner += s * p.half_edges[k];
      if (s > 0.0) pattern |= 1 << k;
    }
    if (seen & (1 << pattern)) return;  // two vertices at one corner
    seen |= 1 << pattern;
    p.deviation = std::max(p.deviation, (v - corner).norm());
  }
  if (!(p.deviation <= 1e-9 * bounding_radius_)) return;
  p.inner_radius = std::numeric_limits<double>::infinity();
  p.min_sine = 1.0;
  for (int k = 0; k < 3; ++k) {
    const Vec3& u = p.half_edges[(k + 1) % 3];
    const Vec3& w = p.half_edges[(k + 2) % 3];
    const Vec3 c = u.cross(w);
    const Vec3 n = c.normalized();
    p.face_normals[k] = n;
    p.inner_radius = std::min(p.inner_radius, std::abs(n.dot(p.half_edges[k])));
    p.min_sine = std::min(p.min_sine, c.norm() / (u.norm() * w.norm()));
  }
  parallelepiped_ = p;
  is_parallelepiped_ = true;
}

PolyhedronShape PolyhedronShape::read(const std::string& path, double scale,
                                      const PolyhedronBuildOptions& options) {
  const TriangleMesh mesh = read_triangle_mesh(path, scale);
  return from_triangles(mesh.vertices, mesh.triangles, path, options);
}

}  // namespace polydem
