// Contact points of two convex polyhedra on their common plane (Höhner et al. 2012, §3 and §3.3).
//
// Rationale
// ---------
// Approach #1 (ContactPointMethod::kPenetratingVertices): every vertex of A beyond the plane towards B
// (n . x > offset) and every vertex of B beyond it towards A (n . y < offset) is a point. The paper applies
// these per body: "each polyhedron is checked separately for contact with the CP" (§3), so body A feels the
// forces at A's own penetrating vertices and B at B's. That reading is what produces the failure of Fig. 5:
// a cube standing with its centre of mass over the edge of another gets four equal forces at its own four
// bottom corners, two of them in mid-air, whose moments cancel, so it never tips. Each point is tagged with
// its source so the caller can apply that reading (take only the points whose source is the body's own
// vertices) or the union.
//
// Approach #2 (kInsideVerticesAndEdgeCrossings, Höhner's refinement, the paper's production setting):
//   1. candidates: the vertices beyond the plane, as in #1;
//   2. a candidate of A is kept only if it is inside B (a half-space test against all faces of B, inclusive
//      within inside_tolerance so vertices lying on a face of the other body, as in Fig. 5 where the side
//      faces are flush, count), and vice versa;
//   3. relevant edges: the edges of a body whose two endpoints are both candidates of step 1 (not of step
//      2: in an edge-edge crossing neither edge has an endpoint inside the other body, yet both edges are
//      relevant, and their crossing is the contact);
//   4. the relevant edges of A and of B are projected onto the plane and intersected pairwise in 2D (an A
//      edge with a B edge; parallel pairs give no point, their overlap ends are already vertices or other
//      crossings); every crossing is a point.
// The points are the corners of (an approximation of) the true contact patch, so their mean lies in the
// patch and a body supported off-centre tips. Points closer than merge_tolerance are merged (a vertex lying
// on an edge of the other body, as in Fig. 5, would otherwise be found both as a vertex and as a crossing,
// and would be weighted twice in the mean).
//
// Position: every point is projected onto the common plane. For the normal force only the tangential
// position matters (n x n = 0), and a point on the plane is the same point for both bodies.
//
// Per-point overlap: the total CP overlap -g for every point. The paper averages the point forces
// (eqs. 7-8), so with the same overlap at every point the pair's normal force is k_n (-g) n whatever the
// number of points: the effective stiffness is k_n, as for spheres, and the points only place the force.
// The alternative, twice each vertex's depth beyond the plane, would give the crossing points (which lie on
// the plane) zero force and make the force depend on how many points happen to be shallow.
//
// Fallback: if the bodies overlap (g < 0) but approach #2 finds no point (possible only in degenerate
// configurations within the tolerances), the plane point is returned as the single point so that the
// overlap is not silently ignored.
//
// Hot path: output and working arrays are caller-owned and reused; nothing allocates once they have grown.
// Step 1 does not scan every vertex: the candidates beyond the plane are a flood fill from the plane's
// extreme vertices (CommonPlane::vertex_a/b) over the vertices near it, in index order as a scan would
// list them (contact_points.cpp, vertices_beyond), and step 3's edges are those around the candidates.
// The points, their order and so the forces are unchanged; PS1, 58 vertices and 120 edges a body, saves
// most (its study bed replayed 1.09 times faster). A plane without its extreme vertices is scanned.
#pragma once

#include <vector>

#include "polydem/common_plane.hpp"

namespace polydem {

enum class ContactPointMethod { kPenetratingVertices, kInsideVerticesAndEdgeCrossings };

enum class ContactPointSource { kVertexOfA, kVertexOfB, kEdgeCrossing, kPlanePoint };

struct ContactPointSettings {
  ContactPointMethod method = ContactPointMethod::kInsideVerticesAndEdgeCrossings;
  // Relative to the sum of the bounding radii: a vertex within this of the other body's face plane is
  // inside; 2D crossings within this of an edge's end are on it.
  double inside_tolerance = 1e-9;
  // Relative to the sum of the bounding radii: points closer than this are one point.
  double merge_tolerance = 1e-7;
};

struct ContactPoint {
  Vec3 position = Vec3::Zero();  // m, on the common plane
  double overlap = 0.0;          // m, >= 0: the total CP overlap -g (see the rationale)
  ContactPointSource source = ContactPointSource::kPlanePoint;
  int feature_a = -1;  // vertex of A (kVertexOfA) or edge of A (kEdgeCrossing), else -1
  int feature_b = -1;  // vertex of B (kVertexOfB) or edge of B (kEdgeCrossing), else -1
};

// Working arrays for find_contact_points, kept by the caller between calls.
struct ContactPointScratch {
  std::vector<char> candidate_a, candidate_b;
  std::vector<int> list_a, list_b;  // the candidates in index order
  std::vector<char> visited;        // the flood fill that finds them
  std::vector<int> stack;
  std::vector<int> edges_a, edges_b;
  // B's relevant edges in the plane's 2D coordinates, each projected once instead of once per edge of A.
  struct Edge2d {
    Eigen::Vector2d start, along;
    double length;
    double end_tolerance;  // inside_tolerance over the length: the crossing's slack in edge parameter
  };
  std::vector<Edge2d> projected_b;
};

// Replaces `out` with the contact points of A and B on `plane` (from find_common_plane). No points when
// plane.gap >= 0.
void find_contact_points(const PolyhedronView& a, const PolyhedronView& b, const CommonPlane& plane,
                         const ContactPointSettings& settings, ContactPointScratch& scratch,
                         std::vector<ContactPoint>& out);

}  // namespace polydem
