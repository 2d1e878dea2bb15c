#include "polydem/polyhedron_patch.hpp"

#include <algorithm>
#include <limits>

namespace polydem {

namespace {

// The interval [lo, hi] of s for which p + s n is inside `body`; empty when lo > hi.
void line_interval(const PolyhedronView& body, const Vec3& p, const Vec3& n, double tolerance, double& lo,
                   double& hi) {
  lo = -std::numeric_limits<double>::infinity();
  hi = std::numeric_limits<double>::infinity();
  const PolyhedronShape& s = *body.shape;
  for (int f = 0; f < s.face_count() && lo <= hi; ++f) {
    const Vec3 m = body.face_normal(f);
    // Inside the face's half-space: m . (p + s n) <= m . v0 + tolerance.
    const double room = m.dot(body.vertices[s.face_loop(f)[0]] - p) + tolerance;
    const double rate = m.dot(n);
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

double overlap_along_normal(const PolyhedronView& a, const PolyhedronView& b, const Vec3& p, const Vec3& n,
                            double tolerance) {
  double lo_a, hi_a, lo_b, hi_b;
  line_interval(a, p, n, tolerance, lo_a, hi_a);
  if (lo_a > hi_a) return 0.0;
  line_interval(b, p, n, tolerance, lo_b, hi_b);
  if (lo_b > hi_b) return 0.0;
  return std::max(0.0, std::min(hi_a, hi_b) - std::max(lo_a, lo_b));
}

}  // namespace polydem
