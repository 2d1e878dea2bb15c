#include "polydem/common_plane.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <span>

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

// --- Support search by climbing (FCP) ---------------------------------------------------------------

// Steepest ascent of m . x over the vertex graph from vertex i; `value` ends as m . x at the returned
// vertex. On a convex polyhedron the end is the global maximum. `stop(value)` abandons the climb (the
// caller has learnt enough: its candidate cannot win).
template <class Stop>
int climb(const PolyhedronView& v, const Vec3& m, int i, double& value, Stop stop) {
  value = m.dot(v.vertices[i]);
  while (!stop(value)) {
    int next = -1;
    for (int j : v.shape->vertex_neighbours(i)) {
      const double d = m.dot(v.vertices[j]);
      if (d > value) {
        value = d;
        next = j;
      }
    }
    if (next < 0) break;
    i = next;
  }
  return i;
}

constexpr auto kNever = [](double) { return false; };

struct Feature {
  CommonPlaneFeature kind = CommonPlaneFeature::kNone;
  int a = -1, b = -1;
};

// A normal with its gap, extreme vertices p (of A) and q (of B) and the candidate it came from. Values
// are computed as the scan in extremes() computes them (B's as n . y + n . shift), so a climb and a scan
// agree bit for bit.
struct State {
  Vec3 normal;
  double gap;
  int p, q;
  Feature feature;
};

// The exact state at unit n, climbing from p and q.
State state_at(const PolyhedronView& a, const PolyhedronView& b, const Vec3& n, const Vec3& shift, int p,
               int q, Feature feature) {
  double max_a = 0.0, neg_b = 0.0;
  p = climb(a, n, p, max_a, kNever);
  q = climb(b, -n, q, neg_b, kNever);
  // -((-n) . y) == n . y exactly, so this is n . y + s as in extremes().
  return {n, (-neg_b + n.dot(shift)) - max_a, p, q, feature};
}

// If g(m) > beat for unit m, sets `out` and returns true: climbs A from p, then B from q, each abandoned
// once the extremes seen so far bound the gap to <= beat (max_a only grows and min_b only shrinks).
bool beats(const PolyhedronView& a, const PolyhedronView& b, const Vec3& m, const Vec3& shift, int p, int q,
           double beat, Feature feature, State& out) {
  const double s = m.dot(shift);
  const double min_b0 = m.dot(b.vertices[q]) + s;
  double max_a = 0.0;
  const int pa = climb(a, m, p, max_a, [&](double x) { return !(min_b0 - x > beat); });
  if (!(min_b0 - max_a > beat)) return false;
  double neg_b = 0.0;
  const Vec3 mb = -m;
  const int qb = climb(b, mb, q, neg_b, [&](double x) { return !((-x + s) - max_a > beat); });
  const double g = (-neg_b + s) - max_a;
  if (!(g > beat)) return false;
  out = {m, g, pa, qb, feature};
  return true;
}

// The vertices within the tie tolerance of an extreme: a flood fill from the extreme vertex (the set
// {x : d . x >= t} of a convex polyhedron's vertices is connected in its graph, since every vertex has a
// path of rising d . x to the top). Beyond kMaxTied vertices the list gives up and every vertex is tested
// instead, which visits the same set.
constexpr int kMaxTied = 64;

template <class In>
struct Tied {
  const PolyhedronView* view;
  In in;  // in(i): vertex i is within the tie tolerance
  int count = 0;
  bool overflow = false;
  std::array<int, kMaxTied> items;

  Tied(const PolyhedronView& v, In is_in, int start) : view(&v), in(is_in) {
    items[count++] = start;
    for (int k = 0; k < count && !overflow; ++k)
      for (int j : v.shape->vertex_neighbours(items[k]))
        if (in(j) && !contains(j)) {
          if (count == kMaxTied) {
            overflow = true;
            break;
          }
          items[count++] = j;
        }
  }
  void sort() {  // index order (insertion sort: the lists are short)
    for (int k = 1; k < count; ++k)
      for (int m = k; m > 0 && items[m - 1] > items[m]; --m) std::swap(items[m - 1], items[m]);
  }
  bool contains(int i) const {
    if (overflow) return in(i);
    for (int k = 0; k < count; ++k)
      if (items[k] == i) return true;
    return false;
  }
  template <class F>
  void for_each(F f) const {
    if (!overflow) {
      for (int k = 0; k < count; ++k) f(items[k]);
    } else {
      for (int i = 0; i < static_cast<int>(view->vertices.size()); ++i)
        if (in(i)) f(i);
    }
  }
};

// A small set of indices already handled; when full it forgets nothing but admits everything (a repeated
// candidate costs time, never correctness).
struct Seen {
  std::array<int, 32> items;
  int count = 0;
  bool insert(int i) {
    for (int k = 0; k < count; ++k)
      if (items[k] == i) return false;
    if (count < static_cast<int>(items.size())) items[count++] = i;
    return true;
  }
};

// An edge with a tied end: its direction (v1 - v0), |d|^2 and its inverse, and the tied end it was reached
// from.
struct EdgeDir {
  Vec3 d;
  double len2;
  double inv_len2;
  int edge;
  int base;
};
constexpr int kEdgeChunk = 32;

// The distinct edges with a tied end (an edge between two tied vertices is taken from its lower-numbered
// end only) that `keep`, handed to f in chunks of up to kEdgeChunk: one chunk unless the tied set is very
// large.
template <class T, class Keep, class F>
void for_each_edge_chunk(const PolyhedronView& v, const T& tied, Keep keep, F f) {
  std::array<EdgeDir, kEdgeChunk> buf;
  int n = 0;
  const auto& edges = v.shape->edges();
  tied.for_each([&](int i) {
    for (int e : v.shape->vertex_edges(i)) {
      const PolyhedronEdge& ed = edges[e];
      const int k = ed.vertices[0] == i ? ed.vertices[1] : ed.vertices[0];
      if (k < i && tied.contains(k)) continue;
      const Vec3 d = v.vertices[ed.vertices[1]] - v.vertices[ed.vertices[0]];
      const double len2 = d.squaredNorm();
      if (!keep(d, len2)) continue;
      buf[n++] = {d, len2, 1.0 / len2, e, i};
      if (n == kEdgeChunk) {
        f(std::span<const EdgeDir>(buf.data(), n));
        n = 0;
      }
    }
  });
  if (n > 0) f(std::span<const EdgeDir>(buf.data(), n));
}

// What every round of one query shares. c_A, c_B and rho: the centres of balls inside A and inside B and
// their radii summed (inner_ball): since max_a(m) >= m . c_A + rho_A and min_b(m) <= m . c_B - rho_B,
// g(m) <= m . (c_B - c_A) - rho, which rules out most candidates with one dot product (those far from
// the centre line) before any support search.
struct Search {
  const PolyhedronView& a;
  const PolyhedronView& b;
  double tie;               // m: ties, improvements, and the margin on the sphere bound
  Vec3 centre_a, centre_b;  // m
  double rho;               // m
};

// The view's own ball, or the sphere about the centre of mass with the smallest face offset as radius.
double inner_ball(const PolyhedronView& v, Vec3& centre) {
  if (v.ball_radius >= 0.0) {
    centre = v.ball_centre;
    return v.ball_radius;
  }
  centre = v.position;
  double r = kInf;
  for (const PolyhedronFace& f : v.shape->faces()) r = std::min(r, f.offset);
  return r;
}

Search make_search(const PolyhedronView& a, const PolyhedronView& b, double tie) {
  Search s{a, b, tie, Vec3::Zero(), Vec3::Zero(), 0.0};
  s.rho = inner_ball(a, s.centre_a);
  s.rho += inner_ball(b, s.centre_b);
  return s;
}

// One FCP round: test the candidate planes (a)-(d) built around the closest vertices for the current
// normal and return the best (which may be the current one). "The closest vertices" (paper §3.2, step 3)
// are all vertices within `tie` of each body's extreme, not just the shortest-link pair: right after a
// face candidate is adopted a whole face is extreme, and the next optimum may hang on any of its corners.
State fcp_round(const Search& search, const State& cur, const Vec3& shift) {
  const PolyhedronView& a = search.a;
  const PolyhedronView& b = search.b;
  const double tie = search.tie;
  const Vec3& n = cur.normal;
  const double s_n = n.dot(shift);
  const double max_a = n.dot(a.vertices[cur.p]);
  const double min_b = n.dot(b.vertices[cur.q]) + s_n;
  auto in_a = [&](int i) { return n.dot(a.vertices[i]) >= max_a - tie; };
  auto in_b = [&](int j) { return n.dot(b.vertices[j]) + s_n <= min_b + tie; };
  const Tied ta(a, in_a, cur.p);
  const Tied tb(b, in_b, cur.q);
  State best = cur;
  const Vec3 centres = search.centre_b + shift - search.centre_a;
  const double rho = search.rho - tie;
  double thr = best.gap + rho;  // a unit m can only win if m . centres > thr
  auto evaluate = [&](const Vec3& m, int p, int q, Feature f) {
    if (beats(a, b, m, shift, p, q, best.gap, f, best)) thr = best.gap + rho;
  };
  // Face normals are tested in the body frame, before they are turned into world space.
  const Vec3 centres_a = a.rotation.transpose() * centres;
  const Vec3 centres_b = b.rotation.transpose() * centres;
  // A direction u with |u|^2 = len2, skipped when too short to carry a direction (parallel edges,
  // coincident vertices, a vertex on an edge's line: their plane is covered by another candidate type),
  // and first tested against the sphere bound u . centres - rho |u| > best without a square root.
  auto consider_dir = [&](const Vec3& u, double len2, double min_len2, int p, int q, Feature f) {
    if (!(len2 > min_len2)) return;
    const double dot = u.dot(centres);
    if (thr >= 0.0 ? (dot <= 0.0 || dot * dot <= thr * thr * len2)
                   : (dot < 0.0 && dot * dot >= thr * thr * len2))
      return;
    evaluate(u / std::sqrt(len2), p, q, f);
  };
  // Every candidate built on an edge (its links and its cross products) is perpendicular to it, and over
  // the unit m perpendicular to e the sphere bound is at most |centres without its e component| - rho.
  const double centres2 = centres.squaredNorm();
  auto keep = [&](const Vec3& e, double len2) {
    const double along = centres.dot(e);
    return thr < 0.0 || centres2 * len2 - along * along > thr * thr * len2;
  };
  const double len_scale = scale_of(a, b);
  const double min_link2 = 1e-18 * len_scale * len_scale;
  using F = CommonPlaneFeature;
  // (b) faces around the closest vertices: outward normals of A, inward normals of B. A face shared by
  // several tied vertices (or the current normal's own face) is tested once.
  {
    Seen seen;
    if (cur.feature.kind == F::kFaceOfA) seen.insert(cur.feature.a);
    ta.for_each([&](int i) {
      for (int f : a.shape->vertex_faces(i))
        if (seen.insert(f) && a.shape->faces()[f].normal.dot(centres_a) > thr)
          evaluate(a.face_normal(f), i, cur.q, {F::kFaceOfA, f, -1});
    });
  }
  {
    Seen seen;
    if (cur.feature.kind == F::kFaceOfB) seen.insert(cur.feature.b);
    tb.for_each([&](int j) {
      for (int f : b.shape->vertex_faces(j))
        if (seen.insert(f) && -b.shape->faces()[f].normal.dot(centres_b) > thr)
          evaluate(-b.face_normal(f), cur.p, j, {F::kFaceOfB, -1, f});
    });
  }
  // (a) perpendicular bisector of pq.
  ta.for_each([&](int i) {
    tb.for_each([&](int j) {
      const Vec3 w = b.vertices[j] + shift - a.vertices[i];
      consider_dir(w, w.squaredNorm(), min_link2, i, j, {F::kVertexVertex, i, j});
    });
  });
  // (d) edge of A with vertex q: the shortest link from the edge's line to q.
  auto links_a = [&](std::span<const EdgeDir> ea) {
    for (const EdgeDir& e : ea)
      tb.for_each([&](int j) {
        const Vec3 w = b.vertices[j] + shift - a.vertices[e.base];
        const Vec3 u = w - (w.dot(e.d) * e.inv_len2) * e.d;
        consider_dir(u, u.squaredNorm(), min_link2, e.base, j, {F::kEdgeOfAVertexOfB, e.edge, j});
      });
  };
  // Each edge list is built once in the usual single-chunk case: B's outside, A's inside.
  bool links_a_done = false;
  for_each_edge_chunk(b, tb, keep, [&](std::span<const EdgeDir> eb) {
    // (d) edge of B with vertex p.
    for (const EdgeDir& e : eb)
      ta.for_each([&](int i) {
        const Vec3 w = b.vertices[e.base] + shift - a.vertices[i];
        const Vec3 u = w - (w.dot(e.d) * e.inv_len2) * e.d;
        consider_dir(u, u.squaredNorm(), min_link2, i, e.base, {F::kVertexOfAEdgeOfB, i, e.edge});
      });
    for_each_edge_chunk(a, ta, keep, [&](std::span<const EdgeDir> ea) {
      if (!links_a_done) links_a(ea);
      // (c) parallel to one edge of each body; the sign that points from A to B along n.
      for (const EdgeDir& e : ea)
        for (const EdgeDir& f : eb) {
          Vec3 c = e.d.cross(f.d);
          if (c.dot(n) < 0.0) c = -c;
          consider_dir(c, c.squaredNorm(), 1e-18 * e.len2 * f.len2, e.base, f.base,
                       {F::kEdgeEdge, e.edge, f.edge});
        }
    });
    links_a_done = true;
  });
  if (!links_a_done) for_each_edge_chunk(a, ta, keep, links_a);
  return best;
}

// Whether the ball of `radius` about x (world) lies inside the view's solid: x at least radius, plus
// twice the face flatness, inside every face plane, less `slack`.
bool ball_inside(const PolyhedronView& v, const Vec3& x, double radius, double slack) {
  const Vec3 local = v.rotation.transpose() * (x - v.position);
  const double need = radius + 2.0 * v.shape->face_flatness() - slack;
  for (const PolyhedronFace& f : v.shape->faces())
    if (!(f.offset - f.normal.dot(local) >= need)) return false;
  return true;
}

// The inscribed-ball certificate (rationale): no plane beats cur's by half the tie tolerance `tie`, so
// a round (which needs to beat it by `tie`) would settle. The slack is needed: the deepest vertex is
// exactly -g(n) from the face plane that n came from, so its ball can never be strictly larger.
bool certified_best(const PolyhedronView& a, const PolyhedronView& b, const State& cur, double tie) {
  const double depth = -cur.gap;
  if (!(depth > 0.0)) return false;
  const double slack = 0.5 * tie;
  return ball_inside(a, b.vertices[cur.q], depth, slack) || ball_inside(b, a.vertices[cur.p], depth, slack);
}

// Whether the ball of `radius` about the origin lies inside v's solid swept by minus the segment [y0, y1]
// (world points): the Minkowski sum has the view's faces, each moved by the segment's end that lies
// deeper along its normal, and one facet for each edge of the view whose two faces the segment
// direction u separates (the silhouette seen along u), normal to the edge and to u. Every test is a
// lower bound of the sum's support along a facet normal, less its own rounding and, for an edge facet,
// the support's change over the computed normal's direction error.
bool ball_inside_swept(const PolyhedronView& v, const Vec3& y0, const Vec3& y1, double radius, double slack) {
  constexpr double eps = 0.5 * std::numeric_limits<double>::epsilon();
  const PolyhedronShape& shape = *v.shape;
  const Mat3 to_body = v.rotation.transpose();
  const Vec3 l0 = to_body * (y0 - v.position), l1 = to_body * (y1 - v.position);
  const Vec3 u = l1 - l0;
  const double u_len = u.norm();
  // The sum lies within `reach` of the origin, which bounds the change of its support per radian.
  const double reach = shape.bounding_radius() + std::max(l0.norm(), l1.norm());
  const double rounding = 16.0 * eps * (v.position.norm() + std::max(y0.norm(), y1.norm()) + reach);
  const double need = radius + 2.0 * shape.face_flatness() - slack + rounding;
  if (!(need < radius + 2.0 * shape.face_flatness())) return false;  // the rounding exceeds the slack
  const auto& faces = shape.faces();
  for (const PolyhedronFace& f : faces)
    if (!(f.offset - std::min(f.normal.dot(l0), f.normal.dot(l1)) >= need)) return false;
  // An edge is kept unless both faces lie clearly on one side of u (a kept non-silhouette edge only
  // adds a valid, stricter test).
  const double side = 1e-9 * u_len;
  const auto& body = shape.vertices();
  for (const PolyhedronEdge& e : shape.edges()) {
    const Vec3& n0 = faces[e.faces[0]].normal;
    const Vec3& n1 = faces[e.faces[1]].normal;
    const double s0 = n0.dot(u), s1 = n1.dot(u);
    if ((s0 > side && s1 > side) || (s0 < -side && s1 < -side)) continue;
    const Vec3& x0 = body[e.vertices[0]];
    const Vec3 d = body[e.vertices[1]] - x0;
    Vec3 m = d.cross(u);
    const double len = m.norm();
    const double sine = len / (d.norm() * u_len);
    if (!(sine > 1e-6)) return false;  // nearly parallel: the facet's normal is too uncertain
    m /= len;
    if (m.dot(n0 + n1) < 0.0) m = -m;
    const double support = m.dot(x0) - std::min(m.dot(l0), m.dot(l1));
    if (!(support - reach * 16.0 * eps / sine >= need)) return false;
  }
  return true;
}

// The swept-ball certificate for an edge-edge contact (rationale): the Minkowski difference A - B holds
// A - e_B and e_A - B for the contact's edges e_A of A and e_B of B; if either holds the ball of radius
// -g(n) about the origin (less half the tie tolerance), no plane beats cur's by that much.
bool swept_ball_certified(const PolyhedronView& a, const PolyhedronView& b, const State& cur, double tie) {
  if (cur.feature.kind != CommonPlaneFeature::kEdgeEdge) return false;
  const double depth = -cur.gap;
  if (!(depth > 0.0)) return false;
  const double slack = 0.5 * tie;
  const PolyhedronEdge& eb = b.shape->edges()[cur.feature.b];
  if (ball_inside_swept(a, b.vertices[eb.vertices[0]], b.vertices[eb.vertices[1]], depth, slack)) return true;
  // A - B holds e_A - B, and the ball (symmetric) lies in it exactly when it lies in B - e_A.
  const PolyhedronEdge& ea = a.shape->edges()[cur.feature.a];
  return ball_inside_swept(b, a.vertices[ea.vertices[0]], a.vertices[ea.vertices[1]], depth, slack);
}

// The parallelepiped certificate (common_plane.hpp): true when both bodies are parallelepipeds and no
// direction can beat cur's gap by half the tie tolerance `tie`, so a round (which must beat it by `tie`)
// would settle. K_A, K_B are the exact parallelepipeds spanned by the computed world centres and half
// edges; every candidate's gap as the round computes it from the posed vertices is at most
// max over K's separating axes of g_K plus the error budget below, and that maximum is taken over the
// 15 axes (3 + 3 face normals, 9 cross products of edge directions), each with the sign towards B.
bool parallelepiped_certified(const PolyhedronView& a, const PolyhedronView& b, const State& cur,
                              double tie) {
  const Parallelepiped* pa = a.shape->parallelepiped();
  const Parallelepiped* pb = b.shape->parallelepiped();
  if (!pa || !pb || !(cur.gap < -tie)) return false;
  // The unit roundoff: one operation's relative rounding error is at most this.
  constexpr double eps = 0.5 * std::numeric_limits<double>::epsilon();
  const double ra = a.shape->bounding_radius(), rb = b.shape->bounding_radius();
  std::array<Vec3, 3> ea, eb;
  std::array<double, 3> la, lb;  // their lengths
  double edges = 0.0;
  for (int k = 0; k < 3; ++k) {
    ea[k] = a.rotation * pa->half_edges[k];
    eb[k] = b.rotation * pb->half_edges[k];
    la[k] = ea[k].norm(), lb[k] = eb[k].norm();
    edges += la[k] + lb[k];
  }
  const Vec3 centres = (b.position + b.rotation * pb->centre) - (a.position + a.rotation * pa->centre);
  // g_K(m) = m . centres - sum_k |m . ea_k| - sum_k |m . eb_k| (closed-form supports), Lipschitz in m
  // with constant `lipschitz`; evaluated with a rounding error below `evaluation`.
  const double lipschitz = centres.norm() + edges;
  const double evaluation = 16.0 * eps * lipschitz;
  // The posed vertices lie within `deviation` of K's corners (template deviation, pose rounding), and
  // a round's gap is within `code` of the exact gap of those vertices: its dot products of coordinates
  // up to `reach` round by 3 eps reach; its climbs end at a vertex that no neighbour beats in floating
  // point, which on a parallelepiped is within 3 (2 deviation + 6 eps reach) of the maximum, so each
  // support is within 8 deviation + 21 eps reach and the gap within twice that; and a candidate normal
  // is unit only to 2 eps (4 eps lipschitz).
  const double reach = std::max(a.position.norm() + ra, b.position.norm() + rb);
  const double deviation = 1.01 * (pa->deviation + pb->deviation) +
                           2.0 * eps * (a.position.norm() + b.position.norm()) + 20.0 * eps * (ra + rb);
  const double code = 16.0 * deviation + 48.0 * eps * reach + 4.0 * eps * lipschitz;
  const double limit = cur.gap + 0.5 * tie - (deviation + code);
  const double inner = pa->inner_radius + pb->inner_radius - 4.0 * eps * (ra + rb);
  // Whether the axis m (unit up to rounding, within `angle` of K's exact axis) could beat the limit.
  auto may_beat = [&](Vec3 m, double angle) {
    double along = m.dot(centres);
    if (along < 0.0) m = -m, along = -along;
    const double slack = lipschitz * angle + evaluation;
    if (-along - inner + slack > limit) return true;   // the sign away from B is not ruled out either
    if (along - inner + slack <= limit) return false;  // the inscribed balls already bound it
    double g = along;
    for (int k = 0; k < 3; ++k) g -= std::abs(m.dot(ea[k])) + std::abs(m.dot(eb[k]));
    return g + slack > limit;
  };
  // A face axis turned into world space is within a few epsilon, over the sine between the half edges
  // it is normal to, of K's own (the cross product of those two world half edges).
  const double face_a = 32.0 * eps / pa->min_sine, face_b = 32.0 * eps / pb->min_sine;
  for (int k = 0; k < 3; ++k) {
    if (may_beat(a.rotation * pa->face_normals[k], face_a)) return false;
    if (may_beat(b.rotation * pb->face_normals[k], face_b)) return false;
  }
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      const Vec3 c = ea[i].cross(eb[j]);
      const double len = c.norm();
      const double sine = len / (la[i] * lb[j]);
      // Nearly parallel edges: the axis's direction is too uncertain to bound (see the rationale).
      if (!(sine > 1e-6)) return false;
      if (may_beat(c / len, 16.0 * eps / sine)) return false;
    }
  return true;
}

// Iterates FCP rounds from `cur` until no candidate beats the current gap by more than the tolerance.
State fcp_iterate(const Search& search, State cur, const Vec3& shift, int max_iterations, int& iterations) {
  for (int it = 0; it < max_iterations; ++it) {
    ++iterations;
    const State next = fcp_round(search, cur, shift);
    if (!(next.gap > cur.gap + search.tie)) break;
    cur = next;
  }
  return cur;
}

// The warm start's candidate rebuilt from the current bodies (true configuration), as a unit normal; false
// when it names no valid candidate.
bool rebuild(const PolyhedronView& a, const PolyhedronView& b, const CommonPlaneWarmStart& w, Vec3& m) {
  const int na = static_cast<int>(a.vertices.size()), nb = static_cast<int>(b.vertices.size());
  const int ea = a.shape->edge_count(), eb = b.shape->edge_count();
  auto ok = [](int i, int n) { return i >= 0 && i < n; };
  auto dir = [](const PolyhedronView& v, int e) {
    const PolyhedronEdge& ed = v.shape->edges()[e];
    return Vec3(v.vertices[ed.vertices[1]] - v.vertices[ed.vertices[0]]);
  };
  auto link = [](const Vec3& w, const Vec3& d) { return Vec3(w - (w.dot(d) / d.squaredNorm()) * d); };
  Vec3 u = Vec3::Zero();
  switch (w.feature) {
    case CommonPlaneFeature::kNone:
      return false;
    case CommonPlaneFeature::kFaceOfA:
      if (!ok(w.index_a, a.shape->face_count())) return false;
      m = a.face_normal(w.index_a);
      return true;
    case CommonPlaneFeature::kFaceOfB:
      if (!ok(w.index_b, b.shape->face_count())) return false;
      m = -b.face_normal(w.index_b);
      return true;
    case CommonPlaneFeature::kVertexVertex:
      if (!ok(w.index_a, na) || !ok(w.index_b, nb)) return false;
      u = b.vertices[w.index_b] - a.vertices[w.index_a];
      break;
    case CommonPlaneFeature::kEdgeEdge:
      if (!ok(w.index_a, ea) || !ok(w.index_b, eb)) return false;
      u = dir(a, w.index_a).cross(dir(b, w.index_b));
      if (u.dot(w.normal) < 0.0) u = -u;
      break;
    case CommonPlaneFeature::kEdgeOfAVertexOfB:
      if (!ok(w.index_a, ea) || !ok(w.index_b, nb)) return false;
      u = link(b.vertices[w.index_b] - a.vertices[a.shape->edges()[w.index_a].vertices[0]],
               dir(a, w.index_a));
      break;
    case CommonPlaneFeature::kVertexOfAEdgeOfB:
      if (!ok(w.index_a, na) || !ok(w.index_b, eb)) return false;
      u = link(b.vertices[b.shape->edges()[w.index_b].vertices[0]] - a.vertices[w.index_a],
               dir(b, w.index_b));
      break;
  }
  const double len = u.norm();
  if (!(len > 1e-9 * scale_of(a, b))) return false;
  m = u / len;
  return true;
}

// The plane at n: gap by a full scan (exact whatever the search did), plane point from the tied pair
// with the shortest link (paper §3.2, step 2: "in case more than one pair ... choose any of them"; we
// take the first in index order).
CommonPlane finish(const PolyhedronView& a, const PolyhedronView& b, const Vec3& n, CommonPlaneMethod method,
                   double tie) {
  const Extremes e = extremes(a, b, n, Vec3::Zero());
  auto in_a = [&](int i) { return n.dot(a.vertices[i]) >= e.max_a - tie; };
  auto in_b = [&](int j) { return n.dot(b.vertices[j]) <= e.min_b + tie; };
  Tied ta(a, in_a, e.p);
  Tied tb(b, in_b, e.q);
  ta.sort();
  tb.sort();
  double best = kInf;
  int p = e.p, q = e.q;
  ta.for_each([&](int i) {
    tb.for_each([&](int j) {
      const double d = (b.vertices[j] - a.vertices[i]).squaredNorm();
      if (d < best) {
        best = d;
        p = i;
        q = j;
      }
    });
  });
  CommonPlane cp;
  cp.normal = n;
  cp.gap = e.gap();
  cp.method = method;
  cp.vertex_a = p;
  cp.vertex_b = q;
  const Vec3 mid = 0.5 * (a.vertices[p] + b.vertices[q]);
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

// tran along n0 by the rule in separate_along, given g0 = g(n0).
Separation separation_for(double g0, double initial_tran, const CommonPlaneSettings& settings, double scale) {
  // Along n0 a translation t of B raises the gap by exactly t, so "no vertex on the wrong side of the
  // midway plane with normal n0" after translating is g(n0) + t > margin; the margin keeps the separated
  // pair from touching, where the closest-pair link has no direction.
  const double margin = 1e3 * settings.tolerance * scale;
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

bool valid_vertex(const PolyhedronView& v, int i) {
  return i >= 0 && i < static_cast<int>(v.vertices.size());
}

CommonPlane fast_common_plane(const PolyhedronView& a, const PolyhedronView& b, const CommonPlaneSettings& s,
                              const CommonPlaneWarmStart* warm) {
  const double tol = s.tolerance * scale_of(a, b);
  const Search search = make_search(a, b, tol);
  State start;
  if (warm) {
    const Vec3 n0 = warm->normal.normalized();
    if (valid_vertex(a, warm->vertex_a) && valid_vertex(b, warm->vertex_b)) {
      start = state_at(a, b, n0, Vec3::Zero(), warm->vertex_a, warm->vertex_b, Feature{});
    } else {
      const Extremes e = extremes(a, b, n0, Vec3::Zero());
      start = {n0, e.gap(), e.p, e.q, Feature{}};
    }
    // The previous candidate rebuilt from the moved bodies: for a persisting contact, the new optimum.
    // Taken also when it only ties with the old normal (a contact at rest), so that the feature stays known.
    Vec3 m;
    if (rebuild(a, b, *warm, m))
      beats(a, b, m, Vec3::Zero(), start.p, start.q, start.gap - tol,
            {warm->feature, warm->index_a, warm->index_b}, start);
  } else {
    const Vec3 n0 = centroid_normal(a, b);
    const Extremes e = extremes(a, b, n0, Vec3::Zero());
    start = {n0, e.gap(), e.p, e.q, Feature{}};
  }
  const Vec3 n0 = start.normal;
  const double g0 = start.gap;
  int iterations = 0;
  bool certified = false;
  Separation sep;
  State result = start;
  if (g0 <= tol) {
    bool settled = false;
    if (warm) {
      // The contact's features usually persist: the in-place loop from the previous plane, which has
      // settled when a round finds nothing better.
      State cur = start;
      for (int rounds = 0; rounds < s.fcp_warm_rounds; ++rounds) {
        ++iterations;
        if ((s.fcp_ball_certificate && certified_best(a, b, cur, tol)) ||
            (s.fcp_parallelepiped_certificate && parallelepiped_certified(a, b, cur, tol)) ||
            (s.fcp_swept_ball_certificate && swept_ball_certified(a, b, cur, tol))) {
          settled = certified = true;
          break;
        }
        const State next = fcp_round(search, cur, Vec3::Zero());
        if (!(next.gap > cur.gap + tol)) {
          settled = true;
          break;
        }
        cur = next;
      }
      result = cur;
    }
    if (!settled) {
      sep = separation_for(g0, warm ? std::abs(warm->gap) : -g0, s, scale_of(a, b));
      const Vec3 shift = sep.translation * n0;
      const State separated = fcp_iterate(search, state_at(a, b, n0, shift, start.p, start.q, start.feature),
                                          shift, s.fcp_max_iterations, iterations);
      // Back in the true configuration: polish with the same candidates, accepting only true improvements.
      State polished = fcp_iterate(
          search, state_at(a, b, separated.normal, Vec3::Zero(), separated.p, separated.q, separated.feature),
          Vec3::Zero(), s.fcp_max_iterations, iterations);
      if (start.gap > polished.gap) polished = start;
      if (polished.gap > result.gap) result = polished;
    }
  } else {
    result = fcp_iterate(search, start, Vec3::Zero(), s.fcp_max_iterations, iterations);
  }
  CommonPlane cp = finish(a, b, result.normal, CommonPlaneMethod::kFastCommonPlane, tol);
  cp.iterations = iterations;
  cp.certified = certified;
  cp.separation_rounds = sep.rounds;
  cp.translation = sep.translation;
  cp.feature = result.feature.kind;
  cp.index_a = result.feature.a;
  cp.index_b = result.feature.b;
  return cp;
}

}  // namespace

double common_plane_gap(const PolyhedronView& a, const PolyhedronView& b, const Vec3& n) {
  return extremes(a, b, n, Vec3::Zero()).gap();
}

bool apart_along(const PolyhedronView& a, const PolyhedronView& b, const Vec3& n, double& gap) {
  double max_a = -kInf;
  for (const Vec3& x : a.vertices) max_a = std::max(max_a, n.dot(x));
  // As extremes() computes min_b (n . y + n . 0, the zero's sign included); min_b - max_a <= n . y -
  // max_a, so one vertex with n . y - max_a <= 0 settles it.
  const double s = n.dot(Vec3(Vec3::Zero()));
  double min_b = kInf;
  for (const Vec3& y : b.vertices) {
    const double d = n.dot(y) + s;
    if (!(d - max_a > 0.0)) return false;
    min_b = std::min(min_b, d);
  }
  gap = min_b - max_a;
  return true;
}

Separation separate_along(const PolyhedronView& a, const PolyhedronView& b, const Vec3& n0,
                          double initial_tran, const CommonPlaneSettings& settings) {
  return separation_for(extremes(a, b, n0, Vec3::Zero()).gap(), initial_tran, settings, scale_of(a, b));
}

CommonPlane find_common_plane(const PolyhedronView& a, const PolyhedronView& b,
                              const CommonPlaneSettings& settings, const CommonPlaneWarmStart* warm) {
  return settings.method == CommonPlaneMethod::kCundall ? cundall(a, b, settings, warm)
                                                        : fast_common_plane(a, b, settings, warm);
}

}  // namespace polydem
