#include "polydem/polyhedron_shape.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <numeric>
#include <sstream>

#include "polydem/error.hpp"
#include "polydem/mesh_file.hpp"

namespace polydem {

namespace {

using Triangle = std::array<int, 3>;

std::string num(double x) {
  std::ostringstream s;
  s.precision(6);
  s << x;
  return s.str();
}

int find_root(std::vector<int>& parent, int i) {
  while (parent[i] != i) i = parent[i] = parent[parent[i]];
  return i;
}

// One directed use of an undirected edge by a triangle.
struct EdgeUse {
  int triangle;
  bool forward;  // the triangle runs min -> max
};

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

}  // namespace

PolyhedronShape PolyhedronShape::from_triangles(const std::vector<Vec3>& input_vertices,
                                                const std::vector<std::array<int, 3>>& input_triangles,
                                                const std::string& label,
                                                const PolyhedronBuildOptions& options) {
  const std::string where = label + ": ";
  if (input_triangles.size() < 4) throw InputError(where + "a closed polyhedron needs at least 4 triangles");
  for (std::size_t i = 0; i < input_vertices.size(); ++i) {
    if (!input_vertices[i].allFinite())
      throw InputError(where + "vertex " + std::to_string(i) + " has a non-finite coordinate");
  }
  for (std::size_t t = 0; t < input_triangles.size(); ++t) {
    for (int v : input_triangles[t]) {
      if (v < 0 || v >= static_cast<int>(input_vertices.size()))
        throw InputError(where + "triangle " + std::to_string(t) + " refers to missing vertex " +
                         std::to_string(v));
    }
  }
  Vec3 lo = input_vertices[0], hi = input_vertices[0];
  for (const Vec3& v : input_vertices) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  const double size = (hi - lo).norm();
  if (!(size > 0.0)) throw InputError(where + "all vertices coincide");
  const double weld = options.weld_tolerance * size;
  const double near_duplicate = options.near_duplicate_tolerance * size;
  const double plane_tol = options.plane_tolerance * size;
  const double area_tol = options.area_tolerance * size * size;

  // Weld: sweep in x order so the pass is O(n log n) plus the close neighbours. Each vertex joins the
  // lowest input index within the tolerance, and welded vertices are numbered in order of first
  // appearance, so messages about a mesh without repeats use the file's own (0-based) vertex numbers.
  std::vector<int> order(input_vertices.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(),
            [&](int a, int b) { return input_vertices[a].x() < input_vertices[b].x(); });
  std::vector<int> rep(input_vertices.size());
  std::iota(rep.begin(), rep.end(), 0);
  for (std::size_t k = 0; k < order.size(); ++k) {
    const int i = order[k];
    for (std::size_t m = k + 1; m < order.size(); ++m) {
      const int j = order[m];
      if (input_vertices[j].x() - input_vertices[i].x() > weld) break;
      if ((input_vertices[j] - input_vertices[i]).norm() <= weld) {
        const int ri = find_root(rep, i), rj = find_root(rep, j);
        rep[std::max(ri, rj)] = std::min(ri, rj);
      }
    }
  }
  std::vector<int> remap(input_vertices.size(), -1);
  std::vector<Vec3> verts;
  for (std::size_t i = 0; i < input_vertices.size(); ++i) {
    const int r = find_root(rep, static_cast<int>(i));
    if (remap[r] < 0) {
      remap[r] = static_cast<int>(verts.size());
      verts.push_back(input_vertices[r]);
    }
    remap[i] = remap[r];
  }
  {
    std::vector<int> by_x(verts.size());
    std::iota(by_x.begin(), by_x.end(), 0);
    std::sort(by_x.begin(), by_x.end(), [&](int a, int b) { return verts[a].x() < verts[b].x(); });
    for (std::size_t k = 0; k < by_x.size(); ++k) {
      for (std::size_t m = k + 1; m < by_x.size(); ++m) {
        const int i = by_x[k], j = by_x[m];
        if (verts[j].x() - verts[i].x() > near_duplicate) break;
        const double d = (verts[j] - verts[i]).norm();
        if (d <= near_duplicate)
          throw InputError(where + "vertices " + std::to_string(std::min(i, j)) + " and " +
                           std::to_string(std::max(i, j)) + " (after welding) are " + num(d) +
                           " m apart: a near-duplicate beyond the weld tolerance " + num(weld) + " m");
      }
    }
  }

  std::vector<Triangle> tris(input_triangles.size());
  std::vector<Vec3> tri_normal(tris.size());
  for (std::size_t t = 0; t < tris.size(); ++t) {
    for (int k = 0; k < 3; ++k) tris[t][k] = remap[input_triangles[t][k]];
    const Vec3 n = (verts[tris[t][1]] - verts[tris[t][0]]).cross(verts[tris[t][2]] - verts[tris[t][0]]);
    if (tris[t][0] == tris[t][1] || tris[t][1] == tris[t][2] || tris[t][0] == tris[t][2] ||
        0.5 * n.norm() <= area_tol)
      throw InputError(where + "triangle " + std::to_string(t) + " is degenerate (zero area)");
    tri_normal[t] = n.normalized();
  }
  {
    std::vector<char> used(verts.size(), 0);
    for (const Triangle& t : tris)
      for (int v : t) used[v] = 1;
    for (std::size_t v = 0; v < verts.size(); ++v) {
      if (!used[v]) throw InputError(where + "vertex " + std::to_string(v) + " is not used by any triangle");
    }
  }

  // Topology: every edge must be used exactly twice, once in each direction.
  std::map<std::pair<int, int>, std::vector<EdgeUse>> edge_uses;
  for (std::size_t t = 0; t < tris.size(); ++t) {
    for (int k = 0; k < 3; ++k) {
      const int a = tris[t][k], b = tris[t][(k + 1) % 3];
      edge_uses[{std::min(a, b), std::max(a, b)}].push_back({static_cast<int>(t), a < b});
    }
  }
  for (std::size_t t = 0; t < tris.size(); ++t) {
    for (int k = 0; k < 3; ++k) {
      const int a = std::min(tris[t][k], tris[t][(k + 1) % 3]),
                b = std::max(tris[t][k], tris[t][(k + 1) % 3]);
      const auto& uses = edge_uses[{a, b}];
      const std::string edge = "edge " + std::to_string(a) + "-" + std::to_string(b);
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
      static_cast<int>(verts.size()) - static_cast<int>(edge_uses.size()) + static_cast<int>(tris.size());
  if (euler != 2)
    throw InputError(where + "the surface is not one closed sphere-like shell (V - E + F = " +
                     std::to_string(euler) + ", expected 2)");

  // Mass properties by the divergence theorem: the solid is the signed sum of the tetrahedra (r, a, b, c)
  // over the outward triangles (a, b, c), with r a reference point inside the bounding box to limit
  // cancellation. Per tetrahedron with corners 0, a, b, c (relative to r) and D = a . (b x c):
  //   volume D/6,  first moment D/24 (a + b + c),
  //   second moment  int x x^T dV = D/120 (a a^T + b b^T + c c^T + s s^T),  s = a + b + c
  // (Tonon, J. Math. Stat. 1 (2004) 8-11, eq. for the canonical tetrahedron; the same closed form underlies
  // Mirtich 1996 and Eberly's "Polyhedral mass properties").
  Vec3 ref = Vec3::Zero();
  for (const Vec3& v : verts) ref += v;
  ref /= static_cast<double>(verts.size());
  double volume = 0.0;
  Vec3 first = Vec3::Zero();
  Mat3 second = Mat3::Zero();
  for (const Triangle& t : tris) {
    const Vec3 a = verts[t[0]] - ref, b = verts[t[1]] - ref, c = verts[t[2]] - ref;
    const double d = a.dot(b.cross(c));
    const Vec3 s = a + b + c;
    volume += d / 6.0;
    first += (d / 24.0) * s;
    second += (d / 120.0) * (a * a.transpose() + b * b.transpose() + c * c.transpose() + s * s.transpose());
  }
  if (!(volume > 0.0))
    throw InputError(where + "inside-out mesh: signed volume " + num(volume) +
                     " m^3 <= 0 (triangles must be counter-clockwise seen from outside)");

  // Convexity: locally no reflex dihedral, then globally no vertex outside any triangle plane (a
  // locally convex closed surface can still wind around twice; the global test rules that out).
  auto plane_distance = [&](int t, int v) { return tri_normal[t].dot(verts[v] - verts[tris[t][0]]); };
  auto far_vertex = [&](int t, int a, int b) {
    for (int v : tris[t])
      if (v != a && v != b) return v;
    return -1;
  };
  for (const auto& [key, uses] : edge_uses) {
    const int t0 = uses[0].triangle, t1 = uses[1].triangle;
    const double d = plane_distance(t0, far_vertex(t1, key.first, key.second));
    if (d > plane_tol)
      throw InputError(where + "non-convex: reflex dihedral at edge " + std::to_string(key.first) + "-" +
                       std::to_string(key.second) + " between triangles " + std::to_string(t0) + " and " +
                       std::to_string(t1));
  }
  for (std::size_t t = 0; t < tris.size(); ++t) {
    for (std::size_t v = 0; v < verts.size(); ++v) {
      const double d = plane_distance(static_cast<int>(t), static_cast<int>(v));
      if (d > plane_tol)
        throw InputError(where + "non-convex: vertex " + std::to_string(v) + " lies " + num(d) +
                         " m outside the plane of triangle " + std::to_string(t));
    }
  }

  // Merge coplanar neighbours (see the header for why). Both far vertices must lie on the other plane.
  std::vector<int> parent(tris.size());
  std::iota(parent.begin(), parent.end(), 0);
  for (const auto& [key, uses] : edge_uses) {
    const int t0 = uses[0].triangle, t1 = uses[1].triangle;
    if (std::abs(plane_distance(t0, far_vertex(t1, key.first, key.second))) <= plane_tol &&
        std::abs(plane_distance(t1, far_vertex(t0, key.first, key.second))) <= plane_tol)
      parent[find_root(parent, t0)] = find_root(parent, t1);
  }
  std::vector<std::vector<int>> groups;
  {
    std::map<int, int> group_of_root;
    for (std::size_t t = 0; t < tris.size(); ++t) {
      auto [it, inserted] =
          group_of_root.try_emplace(find_root(parent, static_cast<int>(t)), static_cast<int>(groups.size()));
      if (inserted) groups.emplace_back();
      groups[it->second].push_back(static_cast<int>(t));
    }
  }
  // Boundary loop of each group: its directed edges whose reverse is not in the group, chained.
  std::vector<std::vector<int>> loops;
  std::vector<int> group_of_tri(tris.size());
  for (std::size_t g = 0; g < groups.size(); ++g)
    for (int t : groups[g]) group_of_tri[t] = static_cast<int>(g);
  for (std::size_t g = 0; g < groups.size(); ++g) {
    std::map<int, int> next;
    for (int t : groups[g]) {
      for (int k = 0; k < 3; ++k) {
        const int a = tris[t][k], b = tris[t][(k + 1) % 3];
        const auto& uses = edge_uses[{std::min(a, b), std::max(a, b)}];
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
  }

  // A polytope vertex touches at least three faces; vertices on fewer lie inside a face or on a straight
  // edge and carry no geometry of their own.
  std::vector<int> face_touches(verts.size(), 0);
  for (const auto& loop : loops)
    for (int v : loop) ++face_touches[v];
  std::vector<int> new_index(verts.size(), -1);
  PolyhedronShape shape;
  shape.label_ = label;
  shape.triangle_count_ = static_cast<int>(tris.size());
  for (std::size_t v = 0; v < verts.size(); ++v) {
    if (face_touches[v] >= 3) {
      new_index[v] = static_cast<int>(shape.vertices_.size());
      shape.vertices_.push_back(verts[v]);
    }
  }
  for (auto& loop : loops) {
    std::vector<int> kept;
    for (int v : loop)
      if (new_index[v] >= 0) kept.push_back(new_index[v]);
    loop = std::move(kept);
  }

  // Centre of mass and principal axes.
  const Vec3 com_rel = first / volume;
  const Mat3 central = second - volume * com_rel * com_rel.transpose();
  const Mat3 inertia = central.trace() * Mat3::Identity() - central;
  Mat3 rot = Mat3::Identity();
  Vec3 moments = inertia.diagonal();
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
  shape.volume_ = volume;
  shape.unit_principal_inertia_ = moments;
  shape.input_rotation_ = rot;
  shape.input_centroid_ = ref + com_rel;
  for (Vec3& v : shape.vertices_) v = rot.transpose() * (v - shape.input_centroid_);
  shape.bounding_radius_ = 0.0;
  for (const Vec3& v : shape.vertices_) shape.bounding_radius_ = std::max(shape.bounding_radius_, v.norm());

  // Faces: Newell's normal of the loop (exact for a planar polygon, averaging for a merged one), offset as
  // the mean over its corners.
  for (const auto& loop : loops) {
    if (loop.size() < 3)
      throw InputError(where +
                       "a face collapsed to fewer than three corners after merging coplanar triangles");
    PolyhedronFace f;
    f.first = static_cast<int>(shape.face_loops_.size());
    f.count = static_cast<int>(loop.size());
    Vec3 n = Vec3::Zero();
    for (std::size_t k = 0; k < loop.size(); ++k)
      n += shape.vertices_[loop[k]].cross(shape.vertices_[loop[(k + 1) % loop.size()]]);
    f.normal = n.normalized();
    f.offset = 0.0;
    for (int v : loop) f.offset += f.normal.dot(shape.vertices_[v]);
    f.offset /= static_cast<double>(loop.size());
    for (int v : loop) {
      if (std::abs(f.normal.dot(shape.vertices_[v]) - f.offset) > plane_tol)
        throw InputError(where + "the coplanar triangles around triangle " +
                         std::to_string(groups[shape.faces_.size()][0]) +
                         " are not flat within the plane tolerance after merging");
    }
    shape.face_loops_.insert(shape.face_loops_.end(), loop.begin(), loop.end());
    shape.faces_.push_back(f);
  }

  // Edges from the loops: each undirected edge once, faces[0] running v0 -> v1.
  std::map<std::pair<int, int>, int> edge_id;
  for (int f = 0; f < shape.face_count(); ++f) {
    const auto loop = shape.face_loop(f);
    for (std::size_t k = 0; k < loop.size(); ++k) {
      const int a = loop[k], b = loop[(k + 1) % loop.size()];
      auto it = edge_id.find({b, a});
      if (it != edge_id.end()) {
        shape.edges_[it->second].faces[1] = f;
      } else {
        edge_id[{a, b}] = static_cast<int>(shape.edges_.size());
        shape.edges_.push_back({{a, b}, {f, -1}});
      }
    }
  }
  const int n = shape.vertex_count();
  std::vector<std::vector<int>> v_edges(n), v_faces(n), v_neigh(n);
  for (int e = 0; e < shape.edge_count(); ++e) {
    const auto [a, b] = shape.edges_[e].vertices;
    v_edges[a].push_back(e);
    v_edges[b].push_back(e);
    v_neigh[a].push_back(b);
    v_neigh[b].push_back(a);
  }
  for (int f = 0; f < shape.face_count(); ++f)
    for (int v : shape.face_loop(f)) v_faces[v].push_back(f);
  fill_csr(n, v_edges, shape.vertex_edges_.offsets, shape.vertex_edges_.items);
  fill_csr(n, v_faces, shape.vertex_faces_.offsets, shape.vertex_faces_.items);
  fill_csr(n, v_neigh, shape.vertex_neighbours_.offsets, shape.vertex_neighbours_.items);
  return shape;
}

PolyhedronShape PolyhedronShape::read(const std::string& path, double scale,
                                      const PolyhedronBuildOptions& options) {
  const TriangleMesh mesh = read_triangle_mesh(path, scale);
  return from_triangles(mesh.vertices, mesh.triangles, path, options);
}

}  // namespace polydem
