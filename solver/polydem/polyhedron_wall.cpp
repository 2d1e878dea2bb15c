#include "polydem/polyhedron_wall.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <string>

#include "polydem/body_pose.hpp"
#include "polydem/contact_assembler.hpp"
#include "polydem/error.hpp"
#include "polydem/geometry.hpp"
#include "polydem/polyhedron_patch.hpp"

namespace polydem {

namespace {

std::uint64_t plane_key(std::uint32_t wall, std::uint32_t triangle) {
  return (static_cast<std::uint64_t>(wall) << 32) | triangle;
}

struct TriangleContact {
  std::uint32_t wall;
  int facet;
  const WallPrism* prism;
  int vertices;  // into Scratch::vertex_pool: the prism's world vertices
  Vec3 normal;   // from the body to the wall
  double overlap;
  int first, count;  // into Scratch::points
};

struct Scratch {
  std::vector<Vec3> vertex_pool;
  ContactPointScratch points_scratch;
  std::vector<ContactPoint> found, points;
  std::vector<TriangleContact> contacts;
  std::vector<PatchPoint> group;
  std::vector<std::size_t> group_contact;  // the triangle contact each group point came from
  std::vector<WorldFace> body_faces, prism_faces;
  std::vector<PointSpring> fresh, old;
  std::vector<WallPlane> old_planes;
  std::vector<int> seen_vertices;
};

PolyhedronView prism_view(const WallPrism& prism, const Vec3& offset, const Vec3* vertices) {
  PolyhedronView v;
  v.shape = prism.shape.get();
  v.position = prism.centroid + offset;
  v.rotation = prism.rotation;
  v.vertices = std::span<const Vec3>(vertices, prism.rest_vertices.size());
  return v;
}

// The plane with normal n between body and prism, midway, as find_common_plane would place it.
CommonPlane plane_along(const PolyhedronView& body, const PolyhedronView& prism, const Vec3& n) {
  CommonPlane plane;
  plane.normal = n;
  plane.gap = common_plane_gap(body, prism, n);
  std::size_t extreme = 0;
  for (std::size_t k = 1; k < body.vertices.size(); ++k) {
    if (n.dot(body.vertices[k]) > n.dot(body.vertices[extreme])) extreme = k;
  }
  plane.point = body.vertices[extreme] + 0.5 * plane.gap * n;
  return plane;
}

// Whether a point within `tol` of x is in the list.
bool has_near(const std::vector<PatchPoint>& points, const Vec3& x, double tol) {
  for (const PatchPoint& p : points) {
    if ((p.position - x).squaredNorm() <= tol * tol) return true;
  }
  return false;
}

struct WallCounts {
  std::int64_t candidates = 0, queries = 0, touching = 0, points = 0;
};

// Whether a body of bounding radius `radius` centred at x can touch the prism's triangle: in front of
// the triangle's plane the prism's nearest point to the centre is on the triangle itself.
bool in_reach(const WallPrism& prism, const Vec3& offset, const Vec3& x, double radius) {
  const double height = prism.normal.dot(x - prism.triangle[0] - offset);
  if (height >= radius) return false;  // the body cannot reach the triangle's plane
  if (height < 0.0) return true;
  const Vec3 local = x - offset;
  return (closest_point_on_triangle(local, prism.triangle[0], prism.triangle[1], prism.triangle[2]).point -
          local)
             .squaredNorm() < radius * radius;
}

// The first of body i's wall triangles that it can touch (into NeighbourLists::wall_refs), or the end of
// its list when it can touch none.
std::uint32_t first_in_reach(const World& w, const StepContext& ctx, std::size_t i) {
  const NeighbourLists& lists = ctx.lists;
  std::uint32_t k = lists.wall_offset[i];
  for (; k < lists.wall_offset[i + 1]; ++k) {
    const WallTriangleRef ref = lists.wall_refs[k];
    if (in_reach(ctx.prisms[ref.wall][ref.triangle], w.wall_offset[ref.wall], w.position[i], w.radius[i]))
      break;
  }
  return k;
}

// Phase 1: the body against each wall triangle in reach from its list entry `first` on (the first in
// reach), one plane search per prism, warm-started from the body's history; the touching ones go to
// scratch.contacts (their points to scratch.points, their prism vertices to scratch.vertex_pool). The
// body's prism planes are replaced by this step's.
void triangle_contacts(World& w, const StepContext& ctx, std::size_t i, std::uint32_t first,
                       const PolyhedronView& body, Scratch& scratch, WallCounts& counts) {
  const NeighbourLists& lists = ctx.lists;
  const PolyhedronContact& settings = ctx.scene.polyhedron_contact;
  std::vector<WallPlane>& planes = w.contacts.wall[i].planes;
  const double radius = w.radius[i];
  const Vec3 x = w.position[i];
  scratch.old_planes.assign(planes.begin(), planes.end());
  planes.clear();
  scratch.contacts.clear();
  scratch.points.clear();
  scratch.vertex_pool.clear();
  for (std::uint32_t k = first; k < lists.wall_offset[i + 1]; ++k) {
    const WallTriangleRef ref = lists.wall_refs[k];
    const WallPrism& prism = ctx.prisms[ref.wall][ref.triangle];
    const Vec3& offset = w.wall_offset[ref.wall];
    if (k != first && !in_reach(prism, offset, x, radius)) continue;
    const int pool = static_cast<int>(scratch.vertex_pool.size());
    for (const Vec3& v : prism.rest_vertices) scratch.vertex_pool.push_back(v + offset);
    PolyhedronView wall_view = prism_view(prism, offset, scratch.vertex_pool.data() + pool);
    // The plane search's sphere bound from a ball under the body (wall_prism.hpp); only its speed
    // depends on it.
    Vec3 ball;
    const double ball_radius = ball_under(prism, offset, x, ball);
    if (ball_radius > 0.0) wall_view.ball_centre = ball, wall_view.ball_radius = ball_radius;
    // Warm start from the last plane, or, for a new contact, from the triangle's normal: the centroid line
    // of a body and a large wall prism says nothing about the contact.
    const std::uint64_t key = plane_key(ref.wall, ref.triangle);
    CommonPlaneWarmStart warm;
    warm.normal = -prism.normal;
    bool found = false;
    for (const WallPlane& old : scratch.old_planes) {
      if (old.key != key) continue;
      warm = old.warm, found = true;
    }
    ++counts.candidates;
    // Apart along the last plane (or the triangle's normal): apart, no search (polyhedron_pair.hpp).
    // A new contact also needs the overlap along the normal (its separation starts from it); a persisting
    // one keeps the gap of its last plane, so it only asks whether the pair is apart.
    double last_gap = 0.0;
    bool apart = false;
    if (found) {
      apart = apart_along(body, wall_view, warm.normal, last_gap);
    } else {
      last_gap = common_plane_gap(body, wall_view, warm.normal);
      apart = last_gap > 0.0;
    }
    if (apart) {
      warm.gap = last_gap;
      planes.push_back(WallPlane{key, warm});
      scratch.vertex_pool.resize(pool);
      continue;
    }
    if (!found) warm.gap = last_gap;
    const CommonPlane plane = find_common_plane(body, wall_view, settings.plane, &warm);
    ++counts.queries;
    planes.push_back(WallPlane{key, warm_start(plane)});
    if (plane.gap >= 0.0) {
      scratch.vertex_pool.resize(pool);
      continue;
    }
    find_contact_points(body, wall_view, plane, settings.points, scratch.points_scratch, scratch.found);
    const int first = static_cast<int>(scratch.points.size());
    scratch.points.insert(scratch.points.end(), scratch.found.begin(), scratch.found.end());
    scratch.contacts.push_back(TriangleContact{ref.wall, prism.facet, &prism, pool, plane.normal, -plane.gap,
                                               first, static_cast<int>(scratch.found.size())});
  }
}

// Phase 2: the patch of the facet whose first triangle contact is contacts[c] (into scratch.group, with
// weights that are not all zero), met along its deepest contact's normal; returns that contact.
const TriangleContact& facet_patch(const World& w, const StepContext& ctx, std::size_t i,
                                   const PolyhedronView& body, std::size_t c, Scratch& scratch) {
  const PolyhedronContact& settings = ctx.scene.polyhedron_contact;
  const bool own_vertices = settings.points.method == ContactPointMethod::kPenetratingVertices;
  const double tol = settings.points.merge_tolerance * (w.radius[i] + w.radius[i]);
  const auto& contacts = scratch.contacts;
  const TriangleContact* deepest = &contacts[c];
  for (std::size_t o = c + 1; o < contacts.size(); ++o) {
    if (contacts[o].wall == contacts[c].wall && contacts[o].facet == contacts[c].facet &&
        contacts[o].overlap > deepest->overlap)
      deepest = &contacts[o];
  }
  const Vec3 normal = deepest->normal;
  scratch.group.clear();
  scratch.group_contact.clear();
  scratch.seen_vertices.clear();
  for (std::size_t o = c; o < contacts.size(); ++o) {
    const TriangleContact& tc = contacts[o];
    if (tc.wall != deepest->wall || tc.facet != deepest->facet) continue;
    const PolyhedronView wall_view =
        prism_view(*tc.prism, w.wall_offset[tc.wall], scratch.vertex_pool.data() + tc.vertices);
    // Every triangle of the facet is met along the deepest contact's normal: a neighbouring triangle's own
    // best plane may be its prism's side face (a sliver), a ghost of the triangulation.
    std::span<const ContactPoint> found(scratch.points.data() + tc.first, static_cast<std::size_t>(tc.count));
    if (tc.normal.dot(normal) < 1.0 - 1e-12) {
      const CommonPlane plane = plane_along(body, wall_view, normal);
      if (plane.gap >= 0.0) continue;
      find_contact_points(body, wall_view, plane, settings.points, scratch.points_scratch, scratch.found);
      found = std::span<const ContactPoint>(scratch.found.data(), scratch.found.size());
    }
    for (const ContactPoint& pt : found) {
      if (own_vertices) {
        if (pt.source != ContactPointSource::kVertexOfA) continue;
        if (std::find(scratch.seen_vertices.begin(), scratch.seen_vertices.end(), pt.feature_a) !=
            scratch.seen_vertices.end())
          continue;
        scratch.seen_vertices.push_back(pt.feature_a);
        scratch.group.push_back(PatchPoint{pt.position, 1.0, point_key(pt, tc.prism->key_salt)});
        continue;
      }
      if (pt.source == ContactPointSource::kVertexOfB && tc.prism->interior_vertex[pt.feature_b]) continue;
      if (pt.source == ContactPointSource::kEdgeCrossing && tc.prism->interior_edge[pt.feature_b]) continue;
      // A body vertex over the shared edge of two triangles is found by both: once.
      if (has_near(scratch.group, pt.position, tol)) continue;
      scratch.group.push_back(PatchPoint{pt.position, 1.0, point_key(pt, tc.prism->key_salt)});
      scratch.group_contact.push_back(o);
    }
  }
  // The weights (approach #2): the overlap along the normal of the body and the point's own triangle's
  // prism. A lone point takes the whole force whatever its weight (w / w and 1 / 1 are both exactly 1),
  // so it keeps weight 1 and no faces are computed for it.
  if (!own_vertices && scratch.group.size() > 1) {
    world_faces(body, normal, scratch.body_faces);
    std::size_t faces_of = contacts.size();  // the contact whose prism faces are in prism_faces
    for (std::size_t k = 0; k < scratch.group.size(); ++k) {
      const std::size_t o = scratch.group_contact[k];
      if (o != faces_of) {
        const TriangleContact& tc = contacts[o];
        world_faces(prism_view(*tc.prism, w.wall_offset[tc.wall], scratch.vertex_pool.data() + tc.vertices),
                    normal, scratch.prism_faces);
        faces_of = o;
      }
      scratch.group[k].weight =
          overlap_along_normal(scratch.body_faces, scratch.prism_faces, scratch.group[k].position, tol);
    }
  }
  if (scratch.group.empty()) {
    for (int m = deepest->first; m < deepest->first + deepest->count; ++m)
      scratch.group.push_back(PatchPoint{scratch.points[m].position, 1.0,
                                         point_key(scratch.points[m], deepest->prism->key_salt)});
  }
  double total = 0.0;
  for (const PatchPoint& pt : scratch.group) total += pt.weight;
  if (!(total > 0.0)) {
    for (PatchPoint& pt : scratch.group) pt.weight = 1.0;
  }
  return *deepest;
}

struct PolyhedronWall {
  template <class Law>
  static void collide(World& w, const StepContext& ctx, KernelOutput& out) {
    if (w.vertex_position.empty()) return;
    const ContactTable<Law>& table = ctx.tables.get<Law>();
    const MultiContact mode = ctx.scene.multi_contact;
    const double max_fraction = out.guard.max_fraction();
    std::atomic<std::int64_t> candidates{0}, queries{0}, touching{0}, point_count{0};
    ctx.parallel.parallel_for(w.body_count(), 32, [&](std::size_t begin, std::size_t end) {
      thread_local Scratch scratch;
      WallCounts counts;
      for (std::size_t i = begin; i < end; ++i) {
        if (wall_kind(w.kind[i]) != PairKind::kPolyhedronWall) continue;
        out.slots[i] = BodyContribution{Vec3::Zero(), Vec3::Zero()};
        // A sleeping body has no moving wall in reach (sleep.hpp): not evaluated, planes and springs kept.
        if (w.asleep[i]) continue;
        // A body with no triangle in reach has no wall contact and keeps no wall history: nothing else
        // to do (no view, no scratch, no assembler).
        const std::uint32_t first = first_in_reach(w, ctx, i);
        WallHistory& history = w.contacts.wall[i];
        if (first == ctx.lists.wall_offset[i + 1]) {
          if (!history.planes.empty()) history.planes.clear();
          if (!history.springs.empty()) history.springs.clear();
          continue;
        }
        const PolyhedronView body = polyhedron_view(w, ctx.scene.templates[w.template_index[i]], i);
        triangle_contacts(w, ctx, i, first, body, scratch, counts);

        // Phase 3: one group per facet, in the order the facets first appear; the body is A, the wall B.
        scratch.old.assign(history.springs.begin(), history.springs.end());
        scratch.fresh.clear();
        const KeyedSprings springs{scratch.old.data(), scratch.old.size(), &scratch.fresh};
        ContactAssembler<Law> contact(table.with_wall(w.template_index[i]), ctx.dt);
        const Vec3 x = w.position[i];
        const auto& contacts = scratch.contacts;
        for (std::size_t c = 0; c < contacts.size(); ++c) {
          bool earlier = false;
          for (std::size_t o = 0; o < c; ++o)
            earlier |= contacts[o].wall == contacts[c].wall && contacts[o].facet == contacts[c].facet;
          if (earlier) continue;
          const TriangleContact& deepest = facet_patch(w, ctx, i, body, c, scratch);
          ++counts.touching;
          counts.points += static_cast<std::int64_t>(scratch.group.size());
          if (deepest.overlap > max_fraction * w.radius[i]) out.guard.report(i);
          double total = 0.0;
          for (const PatchPoint& pt : scratch.group) total += pt.weight;
          const double count = static_cast<double>(scratch.group.size());
          contact.begin_group(GroupRule::kWeightedMean, total, mode == MultiContact::kSum ? count : 1.0);
          ForcePoint point;
          point.normal = deepest.normal;
          point.overlap = deepest.overlap;
          point.radius = w.radius[i];
          point.lever_b = Vec3::Zero();
          for (const PatchPoint& pt : scratch.group) {
            point.lever_a = pt.position - x;
            point.relative_velocity =
                relative_velocity(w.velocity[i], w.angular_velocity[i], point.lever_a,
                                  w.wall_velocity[deepest.wall], Vec3::Zero(), Vec3::Zero());
            point.weight = pt.weight, point.key = pt.key;
            contact.add(point, springs);
          }
          contact.end_group();
        }
        history.springs.assign(scratch.fresh.begin(), scratch.fresh.end());
        out.slots[i] = contact.on_a();
      }
      candidates += counts.candidates, queries += counts.queries, touching += counts.touching,
          point_count += counts.points;
    });
    out.work.candidates += candidates, out.work.plane_queries += queries, out.work.touching += touching,
        out.work.contact_points += point_count;
  }
};

}  // namespace

LawKernels polyhedron_wall_kernels() {
  return law_kernels<PolyhedronWall>();
}

}  // namespace polydem
