// The common plane (CP) between two convex polyhedra (Höhner et al. 2012, §3; Cundall 1988; Nezami et
// al. 2004).
//
// Rationale
// ---------
// The CP replaces "how do two polyhedra touch" by two polyhedron-plane checks. For a unit normal n
// pointing from body A to body B the total gap is
//     g(n) = min_j n . y_j  -  max_i n . x_i          (x_i vertices of A, y_j of B; the paper's eqs. 9-11
//                                                      with the second "max" read as "min")
// and the CP is the plane with the n that maximises g, placed midway (condition 2). g > 0: separated by g;
// g < 0: overlapping by |g|. For separated convex bodies max g is their distance; for overlapping ones it is
// minus the penetration depth along the best separating axis. Every strategy below evaluates g exactly
// for the normal it returns, so gap, normal and plane point are always consistent with each other.
//
// Strategies (CommonPlaneMethod):
// - kCundall: rotate n by +-k u, +-k v (u, v orthonormal to n), move to the best improving trial, halve k
//   when none improves; k from tan(5 deg) for a new contact, tan(0.01 deg) for a warm start, stop below
//   tan(0.01 deg) (paper §3.1, eq. 12). A hill climb: on a ridge of g not aligned with u or v it can stall
//   short of the optimum, as the paper observed; kept as the baseline.
// - kFastCommonPlane: Nezami's FCP (paper §3.2). From the warm-start normal (or the centroid line), take the
//   vertices of each body closest to the plane and test the four candidate types built from the features
//   touching them: (a) the perpendicular bisector of pq; (b) the faces around p or q; (c) e_A x e_B for
//   edges around p and q; (d) the edge-vertex links (n perpendicular to an edge around p, towards q, and
//   vice versa). Adopt the best if it improves g; repeat until no candidate improves ("the CP repeats").
//   For separated bodies the optimum is a closest feature pair (vertex-vertex, edge-vertex, edge-edge,
//   vertex-face), which is exactly one of (a)-(d). "The closest vertices" are all vertices within a tie
//   tolerance of each body's extreme, every tied pair (p, q) contributing candidates, not only the
//   shortest link: after a face candidate is adopted a whole face is extreme, and with only the shortest
//   link's corner the search stalled on 2 of 400 random separated pairs (1.5 % of r_A + r_B short).
//   For overlapping bodies FCP first separates them (below); afterwards, back in the true configuration, the
//   same candidate loop runs once more from the separated result and only accepts improvements of the true
//   g. That in-place pass is our addition: the separated pair's best plane is the true optimum only to
//   first order in the change of normal, and the pass removes the residual at the cost of a few gap
//   evaluations.
// - Separation (inside kFastCommonPlane, for g(n0) <= 0 along the start normal n0): B is translated by
//   tran * n0. tran starts at Nezami's value, |previous gap| for a warm start, or the overlap -g(n0) along
//   n0 for a new contact, and is multiplied by kappa > 1 (the paper's fix) until the pair is really
//   separated: no vertex of either body on the wrong side of the plane with normal n0 placed midway, with a
//   margin. The returned gap is g(n) evaluated in the true configuration. It equals the paper's g_sep - tran
//   when n = n0 and differs from it by tran (1 - n . n0) otherwise; the exact value is what the contact
//   points are computed against.
//
// Hot path: the bodies are PolyhedronView's whose world vertices live in caller-owned scratch vectors;
// nothing here allocates.
#pragma once

#include <span>
#include <vector>

#include "polydem/polyhedron_shape.hpp"
#include "polydem/types.hpp"

namespace polydem {

// One body in world space. `vertices` are the world positions of shape->vertices() (same indices).
struct PolyhedronView {
  const PolyhedronShape* shape = nullptr;
  Vec3 position = Vec3::Zero();      // m, centre of mass
  Mat3 rotation = Mat3::Identity();  // body frame -> world
  std::span<const Vec3> vertices;    // m, world
  Vec3 face_normal(int f) const { return rotation * shape->faces()[f].normal; }
};

// Fills `scratch` with the world vertices (resizing it only if it is too small) and returns the view.
PolyhedronView make_polyhedron_view(const PolyhedronShape& shape, const Vec3& position, const Mat3& rotation,
                                    std::vector<Vec3>& scratch);

enum class CommonPlaneMethod { kCundall, kFastCommonPlane };

struct CommonPlaneSettings {
  CommonPlaneMethod method = CommonPlaneMethod::kFastCommonPlane;
  double cundall_initial_angle = 5.0 * kPi / 180.0;  // rad, new contacts (paper §3.1)
  double cundall_min_angle = 0.01 * kPi / 180.0;     // rad, stop, and start for warm starts
  int cundall_max_iterations = 20000;                // safety cap on trial rounds
  int fcp_max_iterations = 100;                      // safety cap on candidate rounds
  double separation_growth = 1.5;                    // kappa > 1 (paper §3.2)
  int max_separation_rounds = 200;
  // Ties and improvements are judged against tolerance * (bounding radius of A + of B), m: vertices
  // this close to the extreme are all "closest", and a candidate must beat the current gap by this much.
  double tolerance = 1e-12;
};

// The previous step's plane of a persisting contact.
struct CommonPlaneWarmStart {
  Vec3 normal = Vec3::UnitZ();  // unit, A -> B
  double gap = 0.0;             // m
};

struct CommonPlane {
  Vec3 normal = Vec3::UnitZ();  // unit, from A to B
  double gap = 0.0;             // m; g(normal) in the true configuration; < 0 is overlap
  Vec3 point = Vec3::Zero();    // m, on the plane: midway in the normal direction, between the extreme
                                //   vertices p (of A) and q (of B) in the tangential directions
  int iterations = 0;           // candidate rounds (FCP, including the in-place pass) or trial rounds
  int separation_rounds = 0;    // FCP: how often tran was tried (0 when no separation was needed)
  double translation = 0.0;     // m, FCP: the tran that separated the pair (0 when none was needed)
  CommonPlaneMethod method = CommonPlaneMethod::kFastCommonPlane;
  // The plane's offset: n . x = offset for x on the plane.
  double offset() const { return normal.dot(point); }
};

// g(n) for two views (m); n need not be unit (the result then scales with |n|).
double common_plane_gap(const PolyhedronView& a, const PolyhedronView& b, const Vec3& n);

// The CP of A and B. `warm` is the previous plane of a persisting contact, or null for a new contact.
CommonPlane find_common_plane(const PolyhedronView& a, const PolyhedronView& b,
                              const CommonPlaneSettings& settings,
                              const CommonPlaneWarmStart* warm = nullptr);

// Exposed for tests: FCP's separation step. Returns the tran (m) along unit n0 that separates B from A by
// the rule above, and the number of rounds taken.
struct Separation {
  double translation = 0.0;
  int rounds = 0;
};
Separation separate_along(const PolyhedronView& a, const PolyhedronView& b, const Vec3& n0,
                          double initial_tran, const CommonPlaneSettings& settings);

}  // namespace polydem
