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
// Cost of FCP (what makes a round cheap; none of it changes which candidates are tested):
// - Support search: g(m) for a candidate comes from climbing the vertex graph (vertex_neighbours()) from the
//   current extreme vertices instead of scanning every vertex. On a convex polyhedron a vertex that no
//   neighbour beats is the global extreme, so the climb ends where a scan would, after the few vertices
//   between the old and the new extreme; it is abandoned as soon as the extremes seen so far bound the
//   candidate's gap below the best one.
// - Sphere bound: max_a(m) >= m . c_A + rho_A and min_b(m) <= m . c_B - rho_B (rho the radius of a ball
//   about c inside the body: the sphere about the centre of mass with the smallest face offset as radius,
//   or the view's own ball), so g(m) <= m . (c_B - c_A) - rho_A - rho_B. One dot product rules out the
//   candidates far from the centre line (most of them), and all candidates built on an edge (they are
//   perpendicular to it) at once when the bound fails for every direction perpendicular to the edge.
// - The tied ("closest") vertices are a flood fill from the extreme (that set is connected on a convex
//   polyhedron); an edge or face shared by tied vertices is tested once.
// - Warm start: warm_start() keeps the previous extreme vertices (climb starts) and the candidate the
//   normal came from (CommonPlaneFeature), which is rebuilt from the moved bodies; for a persisting contact
//   it is the new optimum, and one round confirms it. For an overlapping pair the in-place loop runs first;
//   if it settles within fcp_warm_rounds rounds that is the answer, otherwise the separation path runs as
//   for a new contact and the better plane is kept. Both end on the same test: no candidate around the
//   final extreme vertices improves g in the true configuration.
// - Inscribed-ball certificate (warm overlapping pairs, our addition): if a vertex x of A has a ball of
//   radius r >= -g(n) about it inside B, then for every unit m, min_b(m) <= m . x - r and
//   max_a(m) >= m . x, so g(m) <= -r <= g(n): no plane beats n, so the confirming round cannot find
//   one either and is skipped (likewise a vertex of B inside A). A body resting on a face with its
//   deepest corner inside the other solid (not over its edge) is settled by about six dot products
//   instead of a round; the answer is the round's, so results do not change. The face planes stand for
//   the solid less face_flatness() (twice, for safety); the rounding of these dot products (~1e-15 m
//   at hopper coordinates) is far inside the tie tolerance a round must beat (1e-12 of the radii).
// - Parallelepiped certificate (warm overlapping pairs of box-like shapes, our addition; it settles the
//   edge-edge contacts the ball certificate cannot, half of those in a cube bed). A parallelepiped K has
//   the closed-form support h(m) = m . c + sum_k |m . e_k| (half edges e_k), and two of them have 15
//   separating axes: their 3 + 3 face normals and the 9 cross products e_i x f_j. For overlapping convex
//   bodies the best plane's normal is a face normal of the Minkowski difference, which is one of these
//   axes, so max over all m of g_K(m) is their maximum (each axis with the sign towards B; the other sign
//   is below -(inscribed radii)). The posed vertices are within a bound of K's corners, so every
//   candidate of a round has a gap, as the round computes it, at most that maximum plus an error budget:
//   the template's deviation from K, the rounding of the pose and of the dot products (a multiple of the
//   machine epsilon times the coordinates' magnitude), and the uncertainty of each computed axis (its
//   direction error over the sine between the two edges, times the Lipschitz constant of g_K). If the
//   maximum plus the budget stays below g(n) + tie/2, the round cannot beat n by the tie tolerance and is
//   skipped; the answer is the round's, so results do not change. Near-parallel edge pairs, whose axis
//   is too uncertain, and coordinates far from the origin, where the budget exceeds tie/2 (for 25 mm bodies
//   at the tolerance of 1e-12 of the radii it fades out between about 0.8 and 1 m from the origin; the
//   hoppers' beds lie within 0.6 m),
//   leave the round to run.
// - Swept-ball certificate (warm overlapping pairs whose plane is an edge-edge candidate, any shapes; our
//   addition). g(m) = -h_D(m) for the Minkowski difference D = A - B, so no plane beats n by more than s
//   when the ball of radius -g(n) - s about the origin lies inside D. D holds A - e_B and e_A - B for the
//   contact's edges e_A and e_B, and each is a convex polytope whose facets are known: A's faces, each
//   moved by the segment's end that lies deeper along its normal, and one facet per edge of A whose two
//   faces the segment's direction separates, normal to that edge and to the segment. If the ball lies
//   within every facet of either, the confirming round is skipped; the answer is the round's, so results
//   do not change. Each facet test uses a lower bound of the support: less its rounding (a multiple of
//   the machine epsilon times the coordinates' magnitude, so the certificate never fires 1 km from the
//   origin, where that exceeds the half tie tolerance), less twice face_flatness() as for the ball, and
//   for an edge facet less the support's change over its computed normal's direction error (the
//   epsilon over the sine between edge and segment; nearly parallel ones leave the round to run). In a
//   settled PS2 bed three quarters of the touching pairs rest edge on edge, where the ball certificate
//   cannot fire; this one settles almost all of them.
// The returned gap is always a full scan at the returned normal, so it stays exact even for a template
// whose merged faces are non-planar within PolyhedronBuildOptions::plane_tolerance, where a climb could
// misjudge a candidate by that much. The sphere bound assumes, like face_normal(), that a view's position,
// rotation and vertices agree (vertices = position + rotation * shape vertices).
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
  // A ball inside the body for FCP's sphere bound (below), when the caller knows a better one than the
  // inscribed sphere about the centre of mass (a wall prism: a ball under the body it meets, not at the
  // far-away centre of a large thin prism). A negative radius: the inscribed sphere about `position`.
  // Only which candidates are skipped depends on it, never the plane found.
  Vec3 ball_centre = Vec3::Zero();  // m, world
  double ball_radius = -1.0;        // m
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
  // Warm-started overlapping pairs: rounds the in-place loop may take before the separation path runs
  // too (0: always the separation path, as for a new contact).
  int fcp_warm_rounds = 2;
  // Warm-started overlapping pairs: skip a round when the inscribed-ball certificate (see the rationale)
  // proves that no plane beats the current one, which is then the round's answer too. Off: always run
  // the round (the certificate's tests compare the two).
  bool fcp_ball_certificate = true;
  // Likewise with the parallelepiped certificate (see the rationale), for pairs of box-like shapes.
  bool fcp_parallelepiped_certificate = true;
  // Likewise with the swept-ball certificate (see the rationale), for edge-edge contacts of any shapes.
  bool fcp_swept_ball_certificate = true;
  double separation_growth = 1.5;  // kappa > 1 (paper §3.2)
  int max_separation_rounds = 200;
  // Ties and improvements are judged against tolerance * (bounding radius of A + of B), m: vertices
  // this close to the extreme are all "closest", and a candidate must beat the current gap by this much.
  double tolerance = 1e-12;
};

// Which FCP candidate a plane's normal came from (paper §3.2, types a-d), with its two indices, so that
// the next step can rebuild the same candidate from the moved bodies instead of searching for it.
enum class CommonPlaneFeature {
  kNone,              // the start normal (centroid line or warm start), or Cundall
  kFaceOfA,           // (b) index_a: face of A
  kFaceOfB,           // (b) index_b: face of B
  kVertexVertex,      // (a) index_a, index_b: vertices
  kEdgeEdge,          // (c) index_a, index_b: edges
  kEdgeOfAVertexOfB,  // (d) index_a: edge of A, index_b: vertex of B
  kVertexOfAEdgeOfB,  // (d) index_a: vertex of A, index_b: edge of B
};

// The previous step's plane of a persisting contact. Only normal and gap are required; the rest (from
// warm_start()) lets FCP start its support search at the old extreme vertices and rebuild the old
// candidate, which a persisting contact usually still has as its optimum.
struct CommonPlaneWarmStart {
  Vec3 normal = Vec3::UnitZ();  // unit, A -> B
  double gap = 0.0;             // m
  int vertex_a = -1;            // CommonPlane::vertex_a/b (-1: FCP scans once)
  int vertex_b = -1;
  CommonPlaneFeature feature = CommonPlaneFeature::kNone;
  int index_a = -1;
  int index_b = -1;
};

struct CommonPlane {
  Vec3 normal = Vec3::UnitZ();  // unit, from A to B
  double gap = 0.0;             // m; g(normal) in the true configuration; < 0 is overlap
  Vec3 point = Vec3::Zero();    // m, on the plane: midway in the normal direction, between the extreme
                                //   vertices p (of A) and q (of B) in the tangential directions
  int iterations = 0;           // candidate rounds (FCP, including the in-place pass) or trial rounds
  bool certified = false;       // FCP: the in-place pass ended on a certificate (see the rationale)
  int separation_rounds = 0;    // FCP: how often tran was tried (0 when no separation was needed)
  double translation = 0.0;     // m, FCP: the tran that separated the pair (0 when none was needed)
  CommonPlaneMethod method = CommonPlaneMethod::kFastCommonPlane;
  int vertex_a = -1;  // p: the extreme vertex of A along normal (of the tied ones, the one used for point)
  int vertex_b = -1;  // q: the extreme vertex of B
  CommonPlaneFeature feature = CommonPlaneFeature::kNone;  // FCP: the candidate the normal came from
  int index_a = -1;
  int index_b = -1;
  // The plane's offset: n . x = offset for x on the plane.
  double offset() const { return normal.dot(point); }
};

// What a persisting contact keeps for the next step's search.
inline CommonPlaneWarmStart warm_start(const CommonPlane& plane) {
  return {plane.normal,  plane.gap,     plane.vertex_a, plane.vertex_b,
          plane.feature, plane.index_a, plane.index_b};
}

// g(n) for two views (m); n need not be unit (the result then scales with |n|).
double common_plane_gap(const PolyhedronView& a, const PolyhedronView& b, const Vec3& n);

// Whether g(n) > 0 (apart along n), and then g(n) in `gap`, bit for bit common_plane_gap's. Stops
// scanning B at the first vertex that proves g(n) <= 0 (then `gap` is left as it was): the test every
// persisting pair makes before its plane search.
bool apart_along(const PolyhedronView& a, const PolyhedronView& b, const Vec3& n, double& gap);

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
