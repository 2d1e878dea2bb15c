#include "polydem/polyhedron_patch.hpp"

#include <algorithm>
#include <limits>

namespace polydem {

namespace {

// The interval [lo, hi] of s for which p + s n is inside the body of `faces`; empty when lo > hi.
void line_interval(const std::vector<WorldFace>& faces, const Vec3& p, double tolerance, double& lo,
                   double& hi) {
  lo = -std::numeric_limits<double>::infinity();
  hi = std::numeric_limits<double>::infinity();
  for (std::size_t f = 0; f < faces.size() && lo <= hi; ++f) {
    const WorldFace& face = faces[f];
    // Inside the face's half-space: m . (p + s n) <= m . v0 + tolerance.
    const double room = face.normal.dot(*face.vertex - p) + tolerance;
    const double rate = face.rate;
    if (rate > 1e-14) {
      hi = std::min(hi, room / rate);
    } else if (rate < -1e-14) {
      lo = std::max(lo, room / rate);
    } else if (room < 0.0) {
      lo = 1.0, hi = 0.0;  // parallel to the face and outside it
    }
  }
}

}  // namespace

void world_faces(const PolyhedronView& body, const Vec3& n, std::vector<WorldFace>& out) {
  const PolyhedronShape& s = *body.shape;
  out.resize(static_cast<std::size_t>(s.face_count()));
  for (int f = 0; f < s.face_count(); ++f) {
    const Vec3 m = body.face_normal(f);
    out[f] = WorldFace{m, &body.vertices[s.face_loop(f)[0]], m.dot(n)};
  }
}

double overlap_along_normal(const std::vector<WorldFace>& a, const std::vector<WorldFace>& b, const Vec3& p,
                            double tolerance) {
  double lo_a, hi_a, lo_b, hi_b;
  line_interval(a, p, tolerance, lo_a, hi_a);
  if (lo_a > hi_a) return 0.0;
  line_interval(b, p, tolerance, lo_b, hi_b);
  if (lo_b > hi_b) return 0.0;
  return std::max(0.0, std::min(hi_a, hi_b) - std::max(lo_a, lo_b));
}

}  // namespace polydem
