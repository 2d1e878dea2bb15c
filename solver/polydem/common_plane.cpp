#include "polydem/common_plane.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace polydem {

PolyhedronView make_polyhedron_view(const PolyhedronShape& shape, const Vec3& position, const Mat3& rotation,
                                    std::vector<Vec3>& scratch) {
  const auto& body = shape.vertices();
  if (scratch.size() < body.size()) scratch.resize(body.size());
  for (std::size_t i = 0; i < body.size(); ++i) scratch[i] = position + rotation * body[i];
  return {&shape, position, rotation, std::span<const Vec3>(scratch.data(), body.size())};
}

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Extreme vertices along n, with B's vertices shifted by `shift` (FCP's temporary separation is applied
// virtually so no vertex array is copied).
struct Extremes {
  double max_a = -kInf;  // max_i n . x_i
  double min_b = kInf;   // min_j n . (y_j + shift)
  int p = -1;
  int q = -1;
  double gap() const { return min_b - max_a; }
};

Extremes extremes(const PolyhedronView& a, const PolyhedronView& b, const Vec3& n, const Vec3& shift) {
  Extremes e;
  for (int i = 0; i < static_cast<int>(a.vertices.size()); ++i) {
    const double d = n.dot(a.vertices[i]);
    if (d > e.max_a) {
      e.max_a = d;
      e.p = i;
    }
  }
  const double s = n.dot(shift);
  for (int j = 0; j < static_cast<int>(b.vertices.size()); ++j) {
    const double d = n.dot(b.vertices[j]) + s;
    if (d < e.min_b) {
      e.min_b = d;
      e.q = j;
    }
  }
  return e;
}

double scale_of(const PolyhedronView& a, const PolyhedronView& b) {
  return a.shape->bounding_radius() + b.shape->bounding_radius();
}

// A start normal from A's to B's centroid; any fixed axis when they coincide (every direction is then
// equally good a guess).
Vec3 centroid_normal(const PolyhedronView& a, const PolyhedronView& b) {
  const Vec3 d = b.position - a.position;
  const double len = d.norm();
  return len > 0.0 ? Vec3(d / len) : Vec3(Vec3::UnitX());
}

// Among the vertices within `tie` of the extremes, the pair (p, q) with the shortest link (paper §3.2,
// step 2: "in case more than one pair ... choose any of them"; we take the first in index order).
void closest_pair(const PolyhedronView& a, const PolyhedronView& b, const Vec3& n, const Vec3& shift,
                  Extremes& e, double tie) {
  const double s = n.dot(shift);
  double best = kInf;
  for (int i = 0; i < static_cast<int>(a.vertices.size()); ++i) {
    if (n.dot(a.vertices[i]) < e.max_a - tie) continue;
    for (int j = 0; j < static_cast<int>(b.vertices.size()); ++j) {
      if (n.dot(b.vertices[j]) + s > e.min_b + tie) continue;
      const double d = (b.vertices[j] + shift - a.vertices[i]).squaredNorm();
      if (d < best) {
        best = d;
        e.p = i;
        e.q = j;
      }
    }
  }
}

struct Best {
  Vec3 normal;
  double gap;
};

// One FCP round: test the candidate planes (a)-(d) built around the closest vertices for the current
// normal and return the best (which may be the current one). "The closest vertices" (paper §3.2, step 3)
// are all vertices within `tie` of each body's extreme, not just the shortest-link pair: right after a
// face candidate is adopted a whole face is extreme, and the next optimum may hang on any of its corners.
Best fcp_round(const PolyhedronView& a, const PolyhedronView& b, const Vec3& n, const Vec3& shift,
               double tie) {
  const Extremes e = extremes(a, b, n, shift);
  const double s_n = n.dot(shift);
  Best best{n, e.gap()};
  auto consider = [&](const Vec3& m) {
    const double g = extremes(a, b, m, shift).gap();
    if (g > best.gap) best = {m, g};
  };
  // Unit-normalise, skipping directions too short to carry a direction (parallel edges, coincident
  // vertices, a vertex on an edge's line): their plane is covered by another candidate type.
  auto consider_dir = [&](const Vec3& m, double reference_length) {
    const double len = m.norm();
    if (len > 1e-9 * reference_length) consider(m / len);
  };
  const double len_scale = scale_of(a, b);
  const auto& edges_a = a.shape->edges();
  const auto& edges_b = b.shape->edges();
  const int na = static_cast<int>(a.vertices.size()), nb = static_cast<int>(b.vertices.size());
  auto tied_a = [&](int i) { return n.dot(a.vertices[i]) >= e.max_a - tie; };
  auto tied_b = [&](int j) { return n.dot(b.vertices[j]) + s_n <= e.min_b + tie; };
  // (b) faces around the closest vertices: outward normals of A, inward normals of B.
  for (int i = 0; i < na; ++i)
    if (tied_a(i))
      for (int f : a.shape->vertex_faces(i)) consider(a.face_normal(f));
  for (int j = 0; j < nb; ++j)
    if (tied_b(j))
      for (int f : b.shape->vertex_faces(j)) consider(-b.face_normal(f));
  for (int i = 0; i < na; ++i) {
    if (!tied_a(i)) continue;
    const Vec3 p = a.vertices[i];
    for (int j = 0; j < nb; ++j) {
      if (!tied_b(j)) continue;
      const Vec3 q = b.vertices[j] + shift;
      const Vec3 w = q - p;
      // (a) perpendicular bisector of pq.
      consider_dir(w, len_scale);
      for (int ea : a.shape->vertex_edges(i)) {
        const Vec3 da = a.vertices[edges_a[ea].vertices[1]] - a.vertices[edges_a[ea].vertices[0]];
        // (c) parallel to one edge of each body; the sign that points from A to B along n.
        for (int eb : b.shape->vertex_edges(j)) {
          const Vec3 db = b.vertices[edges_b[eb].vertices[1]] - b.vertices[edges_b[eb].vertices[0]];
          Vec3 c = da.cross(db);
          if (c.dot(n) < 0.0) c = -c;
          consider_dir(c, da.norm() * db.norm());
        }
        // (d) edge of A with vertex q: the shortest link from the edge's line to q.
        consider_dir(w - (w.dot(da) / da.squaredNorm()) * da, len_scale);
      }
      for (int eb : b.shape->vertex_edges(j)) {
        const Vec3 db = b.vertices[edges_b[eb].vertices[1]] - b.vertices[edges_b[eb].vertices[0]];
        consider_dir(w - (w.dot(db) / db.squaredNorm()) * db, len_scale);
      }
    }
  }
  return best;
}

// Iterates FCP rounds from n until no candidate beats the current gap by more than `improve`.
Best fcp_iterate(const PolyhedronView& a, const PolyhedronView& b, Vec3 n, const Vec3& shift, double tie,
                 double improve, int max_iterations, int& iterations) {
  Best current{n, extremes(a, b, n, shift).gap()};
  for (int it = 0; it < max_iterations; ++it) {
    ++iterations;
    const Best next = fcp_round(a, b, current.normal, shift, tie);
    if (!(next.gap > current.gap + improve)) break;
    current = next;
  }
  return current;
}

CommonPlane finish(const PolyhedronView& a, const PolyhedronView& b, const Vec3& n, CommonPlaneMethod method,
                   double tie) {
  Extremes e = extremes(a, b, n, Vec3::Zero());
  closest_pair(a, b, n, Vec3::Zero(), e, tie);
  CommonPlane cp;
  cp.normal = n;
  cp.gap = e.gap();
  cp.method = method;
  const Vec3 mid = 0.5 * (a.vertices[e.p] + b.vertices[e.q]);
  const double offset = 0.5 * (e.max_a + e.min_b);
  cp.point = mid + (offset - n.dot(mid)) * n;
  return cp;
}

// Two unit vectors completing n to a right-handed orthonormal frame, chosen from the world axis least
// aligned with n so the construction is well conditioned.
void tangent_frame(const Vec3& n, Vec3& u, Vec3& v) {
  Eigen::Index k = 0;
  n.cwiseAbs().minCoeff(&k);
  u = n.cross(Vec3::Unit(k)).normalized();
  v = n.cross(u);
}

CommonPlane cundall(const PolyhedronView& a, const PolyhedronView& b, const CommonPlaneSettings& s,
                    const CommonPlaneWarmStart* warm) {
  Vec3 n = warm ? warm->normal.normalized() : centroid_normal(a, b);
  // Stage 1 (centring the plane so d1 = -d2) is implicit: g and the plane point are computed midway.
  double g = extremes(a, b, n, Vec3::Zero()).gap();
  const double k_min = std::tan(s.cundall_min_angle);
  double k = warm ? k_min : std::tan(s.cundall_initial_angle);
  int iterations = 0;
  while (k >= k_min && iterations < s.cundall_max_iterations) {
    ++iterations;
    Vec3 u, v;
    tangent_frame(n, u, v);
    const Vec3 trials[4] = {n + k * u, n - k * u, n + k * v, n - k * v};
    Vec3 best_n = n;
    double best_g = g;
    for (const Vec3& t : trials) {
      const Vec3 m = t.normalized();
      const double gm = extremes(a, b, m, Vec3::Zero()).gap();
      if (gm > best_g) {
        best_g = gm;
        best_n = m;
      }
    }
    if (best_g > g) {
      n = best_n;
      g = best_g;
    } else {
      k *= 0.5;
    }
  }
  CommonPlane cp = finish(a, b, n, CommonPlaneMethod::kCundall, s.tolerance * scale_of(a, b));
  cp.iterations = iterations;
  return cp;
}

CommonPlane fast_common_plane(const PolyhedronView& a, const PolyhedronView& b, const CommonPlaneSettings& s,
                              const CommonPlaneWarmStart* warm) {
  const double tol = s.tolerance * scale_of(a, b);
  const Vec3 n0 = warm ? Vec3(warm->normal.normalized()) : centroid_normal(a, b);
  const double g0 = extremes(a, b, n0, Vec3::Zero()).gap();
  int iterations = 0;
  Separation sep;
  Vec3 n = n0;
  if (g0 <= tol) {
    sep = separate_along(a, b, n0, warm ? std::abs(warm->gap) : -g0, s);
    n = fcp_iterate(a, b, n0, sep.translation * n0, tol, tol, s.fcp_max_iterations, iterations).normal;
    // Back in the true configuration: polish with the same candidates, accepting only true improvements.
    n = fcp_iterate(a, b, n, Vec3::Zero(), tol, tol, s.fcp_max_iterations, iterations).normal;
    if (extremes(a, b, n0, Vec3::Zero()).gap() > extremes(a, b, n, Vec3::Zero()).gap()) n = n0;
  } else {
    n = fcp_iterate(a, b, n0, Vec3::Zero(), tol, tol, s.fcp_max_iterations, iterations).normal;
  }
  CommonPlane cp = finish(a, b, n, CommonPlaneMethod::kFastCommonPlane, tol);
  cp.iterations = iterations;
  cp.separation_rounds = sep.rounds;
  cp.translation = sep.translation;
  return cp;
}

}  // namespace

double common_plane_gap(const PolyhedronView& a, const PolyhedronView& b, const Vec3& n) {
  return extremes(a, b, n, Vec3::Zero()).gap();
}

Separation separate_along(const PolyhedronView& a, const PolyhedronView& b, const Vec3& n0,
                          double initial_tran, const CommonPlaneSettings& settings) {
  // Along n0 a translation t of B raises the gap by exactly t, so "no vertex on the wrong side of the
  // midway plane with normal n0" after translating is g(n0) + t > margin; the margin keeps the separated
  // pair from touching, where the closest-pair link has no direction.
  const double margin = 1e3 * settings.tolerance * scale_of(a, b);
  const double g0 = extremes(a, b, n0, Vec3::Zero()).gap();
  Separation sep;
  if (g0 > margin) return sep;
  double t = std::max(initial_tran, margin);
  for (sep.rounds = 1; sep.rounds <= settings.max_separation_rounds; ++sep.rounds) {
    if (g0 + t > margin) break;
    t *= settings.separation_growth;
  }
  sep.translation = t;
  return sep;
}

CommonPlane find_common_plane(const PolyhedronView& a, const PolyhedronView& b,
                              const CommonPlaneSettings& settings, const CommonPlaneWarmStart* warm) {
  return settings.method == CommonPlaneMethod::kCundall ? cundall(a, b, settings, warm)
                                                        : fast_common_plane(a, b, settings, warm);
}

}  // namespace polydem
