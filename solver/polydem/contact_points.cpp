#include "polydem/contact_points.hpp"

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

  scratch.candidate_a.assign(na, 0);
  scratch.candidate_b.assign(nb, 0);
  for (int i = 0; i < na; ++i) {
    if (n.dot(a.vertices[i]) <= offset) continue;
    scratch.candidate_a[i] = 1;
    if (!refined || inside(b, a.vertices[i], inside_tol))
      add_point(out, {project(a.vertices[i]), overlap, ContactPointSource::kVertexOfA, i, -1}, merge);
  }
  for (int j = 0; j < nb; ++j) {
    if (n.dot(b.vertices[j]) >= offset) continue;
    scratch.candidate_b[j] = 1;
    if (!refined || inside(a, b.vertices[j], inside_tol))
      add_point(out, {project(b.vertices[j]), overlap, ContactPointSource::kVertexOfB, -1, j}, merge);
  }
  if (!refined) return;

  scratch.edges_a.clear();
  scratch.edges_b.clear();
  const auto& ea = a.shape->edges();
  const auto& eb = b.shape->edges();
  for (int e = 0; e < static_cast<int>(ea.size()); ++e) {
    if (scratch.candidate_a[ea[e].vertices[0]] && scratch.candidate_a[ea[e].vertices[1]])
      scratch.edges_a.push_back(e);
  }
  for (int e = 0; e < static_cast<int>(eb.size()); ++e) {
    if (scratch.candidate_b[eb[e].vertices[0]] && scratch.candidate_b[eb[e].vertices[1]])
      scratch.edges_b.push_back(e);
  }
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
