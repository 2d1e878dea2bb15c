#include "polydem/contact_points.hpp"

#include <algorithm>
#include <cmath>

namespace polydem {

namespace {

bool inside(const PolyhedronView& body, const Vec3& x, double tol) {
  const auto& faces = body.shape->faces();
  const Vec3 local = body.rotation.transpose() * (x - body.position);
  for (const PolyhedronFace& f : faces) {
    if (f.normal.dot(local) > f.offset + tol) return false;
  }
  return true;
}

// The vertices of `v` beyond the plane (beyond(i)), in index order, into `out`, as a scan of every vertex
// would list them, but visiting only those near it: a flood fill from `start` over the vertices with
// near(i) (within a margin of the plane on the far side too), each then tested exactly. On a convex
// polyhedron every vertex beyond the plane has a path of rising n . x to the extreme vertex, and along it
// the computed values stay within rounding, and twice the faces' flatness, of rising, so the margin
// (far above both) keeps the path inside the fill. False, with `out` untouched, when `start` is not near
// the plane (a caller's plane without its extreme vertices): then scan.
template <class Near, class Beyond>
bool vertices_beyond(const PolyhedronView& v, int start, Near near, Beyond beyond,
                     ContactPointScratch& scratch, std::vector<int>& out) {
  const int n = static_cast<int>(v.vertices.size());
  if (start < 0 || start >= n || !near(start)) return false;
  scratch.visited.assign(n, 0);
  scratch.stack.clear();
  scratch.stack.push_back(start);
  scratch.visited[start] = 1;
  out.clear();
  while (!scratch.stack.empty()) {
    const int i = scratch.stack.back();
    scratch.stack.pop_back();
    if (beyond(i)) out.push_back(i);
    for (int j : v.shape->vertex_neighbours(i))
      if (!scratch.visited[j] && near(j)) {
        scratch.visited[j] = 1;
        scratch.stack.push_back(j);
      }
  }
  std::sort(out.begin(), out.end());
  return true;
}

// Appends p unless an earlier point lies within `merge` of it.
void add_point(std::vector<ContactPoint>& out, const ContactPoint& p, double merge) {
  for (const ContactPoint& q : out) {
    if ((q.position - p.position).squaredNorm() <= merge * merge) return;
  }
  out.push_back(p);
}

}  // namespace

void find_contact_points(const PolyhedronView& a, const PolyhedronView& b, const CommonPlane& plane,
                         const ContactPointSettings& settings, ContactPointScratch& scratch,
                         std::vector<ContactPoint>& out) {
  out.clear();
  if (!(plane.gap < 0.0)) return;
  const Vec3& n = plane.normal;
  const double offset = plane.offset();
  const double overlap = -plane.gap;
  const double scale = a.shape->bounding_radius() + b.shape->bounding_radius();
  const double inside_tol = settings.inside_tolerance * scale;
  const double merge = settings.merge_tolerance * scale;
  auto project = [&](const Vec3& x) -> Vec3 { return x - (n.dot(x) - offset) * n; };
  const int na = static_cast<int>(a.vertices.size()), nb = static_cast<int>(b.vertices.size());
  const bool refined = settings.method == ContactPointMethod::kInsideVerticesAndEdgeCrossings;

  // Step 1's candidates, found from the plane's extreme vertices (vertices_beyond) or by a scan.
  auto beyond_a = [&](int i) { return n.dot(a.vertices[i]) > offset; };
  auto beyond_b = [&](int j) { return n.dot(b.vertices[j]) < offset; };
  const double margin_a = 1e-9 * scale + 4.0 * a.shape->face_flatness();
  const double margin_b = 1e-9 * scale + 4.0 * b.shape->face_flatness();
  auto near_a = [&](int i) { return n.dot(a.vertices[i]) > offset - margin_a; };
  auto near_b = [&](int j) { return n.dot(b.vertices[j]) < offset + margin_b; };
  auto scan = [](int count, auto beyond, std::vector<int>& list) {
    list.clear();
    for (int i = 0; i < count; ++i)
      if (beyond(i)) list.push_back(i);
  };
  if (!vertices_beyond(a, plane.vertex_a, near_a, beyond_a, scratch, scratch.list_a))
    scan(na, beyond_a, scratch.list_a);
  if (!vertices_beyond(b, plane.vertex_b, near_b, beyond_b, scratch, scratch.list_b))
    scan(nb, beyond_b, scratch.list_b);
  scratch.candidate_a.assign(na, 0);
  scratch.candidate_b.assign(nb, 0);
  for (int i : scratch.list_a) {
    scratch.candidate_a[i] = 1;
    if (!refined || inside(b, a.vertices[i], inside_tol))
      add_point(out, {project(a.vertices[i]), overlap, ContactPointSource::kVertexOfA, i, -1}, merge);
  }
  for (int j : scratch.list_b) {
    scratch.candidate_b[j] = 1;
    if (!refined || inside(a, b.vertices[j], inside_tol))
      add_point(out, {project(b.vertices[j]), overlap, ContactPointSource::kVertexOfB, -1, j}, merge);
  }
  if (!refined) return;

  // Step 3's edges, in index order: each edge between two candidates from its lower end.
  const auto& ea = a.shape->edges();
  const auto& eb = b.shape->edges();
  auto relevant = [](const PolyhedronView& v, const std::vector<int>& list,
                     const std::vector<char>& candidate, std::vector<int>& edges) {
    edges.clear();
    for (int i : list)
      for (int e : v.shape->vertex_edges(i)) {
        const PolyhedronEdge& ed = v.shape->edges()[e];
        const int k = ed.vertices[0] == i ? ed.vertices[1] : ed.vertices[0];
        if (k > i && candidate[k]) edges.push_back(e);
      }
    std::sort(edges.begin(), edges.end());
  };
  relevant(a, scratch.list_a, scratch.candidate_a, scratch.edges_a);
  relevant(b, scratch.list_b, scratch.candidate_b, scratch.edges_b);
  if (!scratch.edges_a.empty() && !scratch.edges_b.empty()) {
    // 2D coordinates in the plane: (u, v) orthonormal to n.
    Eigen::Index k = 0;
    n.cwiseAbs().minCoeff(&k);
    const Vec3 u = n.cross(Vec3::Unit(k)).normalized();
    const Vec3 v = n.cross(u);
    auto to2d = [&](const Vec3& x) { return Eigen::Vector2d(u.dot(x), v.dot(x)); };
    auto cross2 = [](const Eigen::Vector2d& p, const Eigen::Vector2d& q) {
      return p.x() * q.y() - p.y() * q.x();
    };
    scratch.projected_b.clear();
    for (int e2 : scratch.edges_b) {
      const Eigen::Vector2d q0 = to2d(b.vertices[eb[e2].vertices[0]]);
      const Eigen::Vector2d s = to2d(b.vertices[eb[e2].vertices[1]]) - q0;
      const double length = s.norm();
      scratch.projected_b.push_back({q0, s, length, inside_tol / length});
    }
    for (int e1 : scratch.edges_a) {
      const Eigen::Vector2d p0 = to2d(a.vertices[ea[e1].vertices[0]]);
      const Eigen::Vector2d r = to2d(a.vertices[ea[e1].vertices[1]]) - p0;
      const double r_norm = r.norm();
      const double tol_r = inside_tol / r_norm;
      for (std::size_t k = 0; k < scratch.edges_b.size(); ++k) {
        const int e2 = scratch.edges_b[k];
        const Eigen::Vector2d& q0 = scratch.projected_b[k].start;
        const Eigen::Vector2d& s = scratch.projected_b[k].along;
        const double denom = cross2(r, s);
        // Parallel (or collinear) projections: no isolated crossing.
        if (std::abs(denom) <= 1e-12 * r_norm * scratch.projected_b[k].length) continue;
        const Eigen::Vector2d w = q0 - p0;
        const double t = cross2(w, s) / denom;  // along r
        if (t < -tol_r || t > 1.0 + tol_r) continue;
        const double w_s = cross2(w, r) / denom;  // along s
        const double tol_s = scratch.projected_b[k].end_tolerance;
        if (w_s < -tol_s || w_s > 1.0 + tol_s) continue;
        const Eigen::Vector2d x = p0 + t * r;
        add_point(out,
                  {x.x() * u + x.y() * v + offset * n, overlap, ContactPointSource::kEdgeCrossing, e1, e2},
                  merge);
      }
    }
  }
  if (out.empty()) out.push_back({plane.point, overlap, ContactPointSource::kPlanePoint, -1, -1});
}

}  // namespace polydem
