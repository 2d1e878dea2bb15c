#include "polydem/sphere_wall.hpp"

#include <algorithm>
#include <cmath>
#include <span>

#include "polydem/contact_assembler.hpp"
#include "polydem/error.hpp"
#include "polydem/geometry.hpp"

namespace polydem {

namespace {

enum class Feature : std::uint64_t { kFacet = 0, kEdge = 1, kVertex = 2 };

std::uint64_t feature_key(std::uint32_t wall, Feature kind, std::uint64_t index) {
  return (static_cast<std::uint64_t>(wall) << 40) | (static_cast<std::uint64_t>(kind) << 36) | index;
}

struct Touch {
  std::uint32_t wall;
  std::uint32_t triangle;
  TriangleRegion region;
  Vec3 point;  // closest point, world frame
  double dist_sq;
  std::uint64_t key;
};

bool is_face(const Touch& t) {
  return t.region == TriangleRegion::kFace;
}

// Facets that meet at the touch's edge or vertex.
bool feature_touches_facet(const Wall& wall, const Touch& t, int facet) {
  const int k = static_cast<int>(t.region);
  if (k <= static_cast<int>(TriangleRegion::kEdge2) && k >= static_cast<int>(TriangleRegion::kEdge0)) {
    const auto& ef = wall.edge_facets[wall.edges[t.triangle][k - 1]];
    return ef[0] == facet || ef[1] == facet;
  }
  const int vertex = wall.triangles[t.triangle][k - static_cast<int>(TriangleRegion::kVertex0)];
  const auto& vf = wall.vertex_facets[vertex];
  return std::find(vf.begin(), vf.end(), facet) != vf.end();
}

// A cluster's candidate triangles that its bounding sphere (centre x, radius R) reaches this step, in list
// order. The list was built with the skin, so a resting cluster's list holds triangles only the skin
// reaches; each would otherwise be tested against every one of its (up to ~30) contact spheres. Every
// contact sphere lies inside the bounding sphere (R is the largest |c_k| + r_k), so a triangle farther
// than R touches none of them; the margin covers the rounding of the sub-sphere poses, and the kept
// triangles are then tested exactly as before, so the touches are the same.
void triangles_in_reach(const World& world, const std::vector<Wall>& walls,
                        std::span<const WallTriangleRef> refs, const Vec3& x, double radius,
                        std::vector<WallTriangleRef>& kept) {
  kept.clear();
  const double reach = radius * (1.0 + 1e-9);
  for (const WallTriangleRef ref : refs) {
    const Wall& wall = walls[ref.wall];
    const Vec3 local = x - world.wall_offset[ref.wall];
    const auto& tri = wall.triangles[ref.triangle];
    const double plane = wall.normals[ref.triangle].dot(local - wall.vertices[tri[0]]);
    if (plane >= reach || plane <= -reach) continue;
    const Vec3 nearest =
        closest_point_on_triangle(local, wall.vertices[tri[0]], wall.vertices[tri[1]], wall.vertices[tri[2]])
            .point;
    if ((nearest - local).squaredNorm() < reach * reach) kept.push_back(ref);
  }
}

// Rules 1 and the feature keys: the nearest point per facet of every candidate triangle touching the
// sphere (p, r). Returns the number of touches written.
int find_touches(const World& world, const std::vector<Wall>& walls, std::span<const WallTriangleRef> refs,
                 std::size_t i, const Vec3& p, double r, Touch* touches) {
  int count = 0;
  for (const WallTriangleRef ref : refs) {
    const Wall& wall = walls[ref.wall];
    const Vec3& offset = world.wall_offset[ref.wall];
    const auto& tri = wall.triangles[ref.triangle];
    const Vec3 local = p - offset;
    // The distance to the triangle is at least the distance to its plane: a cheap reject first.
    const double plane = wall.normals[ref.triangle].dot(local - wall.vertices[tri[0]]);
    if (plane >= r || plane <= -r) continue;
    const TrianglePoint cp =
        closest_point_on_triangle(local, wall.vertices[tri[0]], wall.vertices[tri[1]], wall.vertices[tri[2]]);
    const Vec3 q = cp.point + offset;
    const double dist_sq = (p - q).squaredNorm();
    if (dist_sq >= r * r) continue;
    // Rule 1: keep the nearest point per facet.
    const int facet = wall.facet[ref.triangle];
    int same = -1;
    for (int m = 0; m < count; ++m) {
      if (touches[m].wall == ref.wall && wall.facet[touches[m].triangle] == facet) same = m;
    }
    const Touch touch{ref.wall, ref.triangle, cp.region, q, dist_sq, 0};
    if (same >= 0) {
      if (dist_sq < touches[same].dist_sq) touches[same] = touch;
    } else if (count < 32) {
      touches[count++] = touch;
    } else {
      throw SimulationError("body " + std::to_string(world.id[i]) + " touches more than 32 wall facets");
    }
  }
  for (int m = 0; m < count; ++m) {
    Touch& tm = touches[m];
    const Wall& wall = walls[tm.wall];
    const int k = static_cast<int>(tm.region);
    if (is_face(tm)) {
      tm.key = feature_key(tm.wall, Feature::kFacet, wall.facet[tm.triangle]);
    } else if (k <= static_cast<int>(TriangleRegion::kEdge2)) {
      tm.key = feature_key(tm.wall, Feature::kEdge, wall.edges[tm.triangle][k - 1]);
    } else {
      tm.key = feature_key(tm.wall, Feature::kVertex,
                           wall.triangles[tm.triangle][k - static_cast<int>(TriangleRegion::kVertex0)]);
    }
  }
  return count;
}

// Rules 2 and 3 for touch m.
bool shadowed(const std::vector<Wall>& walls, const Touch* touches, int count, int m) {
  const Touch& tm = touches[m];
  if (is_face(tm)) return false;
  for (int o = 0; o < count; ++o) {
    if (o != m && is_face(touches[o]) && touches[o].wall == tm.wall &&
        feature_touches_facet(walls[tm.wall], tm, walls[tm.wall].facet[touches[o].triangle]))
      return true;
  }
  for (int o = 0; o < m; ++o) {
    if (touches[o].key == tm.key) return true;
  }
  return false;
}

// A touch waiting for its group: clusters combine their touches per wall.
struct WallPoint {
  std::uint32_t wall;
  ForcePoint point;
};

struct SphereWall {
  template <class Law>
  static void collide(World& world, const StepContext& ctx, KernelOutput& out) {
    const std::vector<Wall>& walls = ctx.scene.walls;
    const std::vector<ShapeTemplate>& templates = ctx.scene.templates;
    const NeighbourLists& lists = ctx.lists;
    const ContactTable<Law>& table = ctx.tables.get<Law>();
    const GroupRule cluster_rule =
        ctx.scene.multi_contact == MultiContact::kMean ? GroupRule::kMean : GroupRule::kSum;
    const double max_fraction = out.guard.max_fraction();
    ctx.parallel.parallel_for(world.body_count(), 128, [&](std::size_t begin, std::size_t end) {
      thread_local PointSprings old;
      thread_local std::vector<WallPoint> points;
      thread_local std::vector<WallTriangleRef> in_reach;
      for (std::size_t i = begin; i < end; ++i) {
        if (wall_kind(world.kind[i]) != PairKind::kSphereWall) continue;
        // A sleeping body has no moving wall in reach (sleep.hpp): not evaluated, the springs kept.
        if (world.asleep[i]) {
          out.slots[i] = BodyContribution{Vec3::Zero(), Vec3::Zero()};
          continue;
        }
        PointSprings& springs = world.contacts.wall[i].springs;
        if (lists.wall_offset[i] == lists.wall_offset[i + 1] && springs.empty()) {
          out.slots[i] = BodyContribution{Vec3::Zero(), Vec3::Zero()};
          continue;
        }
        const ShapeTemplate& shape = templates[world.template_index[i]];
        const bool cluster = world.kind[i] == ShapeKind::kCluster;
        std::span<const WallTriangleRef> refs(lists.wall_refs.data() + lists.wall_offset[i],
                                              lists.wall_offset[i + 1] - lists.wall_offset[i]);
        if (shape.sphere_radii.size() > 1) {
          triangles_in_reach(world, walls, refs, world.position[i], world.radius[i], in_reach);
          refs = std::span<const WallTriangleRef>(in_reach.data(), in_reach.size());
        }
        // The touches of every contact sphere; the wall is body A, the sphere body B.
        points.clear();
        for (std::size_t k = 0; k < shape.sphere_radii.size(); ++k) {
          const Vec3& p = cluster ? world.element_position[world.element_begin[i] + k] : world.position[i];
          const double r = shape.sphere_radii[k];
          Touch touches[32];
          const int count = find_touches(world, walls, refs, i, p, r, touches);
          for (int m = 0; m < count; ++m) {
            const Touch& tm = touches[m];
            if (shadowed(walls, touches, count, m)) continue;
            const double dist = std::sqrt(tm.dist_sq);
            ForcePoint point;
            point.normal =
                dist > 1e-12 * r ? Vec3((p - tm.point) / dist) : walls[tm.wall].normals[tm.triangle];
            point.overlap = r - dist;
            if (point.overlap > max_fraction * r) out.guard.report(i);
            // Lever from the body's centre of mass: through the sub-sphere's centre for clusters (eq. 4).
            point.lever_b = -r * point.normal;
            if (!shape.sphere_centers[k].isZero(0.0)) point.lever_b = p - world.position[i] + point.lever_b;
            point.lever_a = Vec3::Zero();
            point.relative_velocity =
                relative_velocity(world.wall_velocity[tm.wall], Vec3::Zero(), Vec3::Zero(), world.velocity[i],
                                  world.angular_velocity[i], point.lever_b);
            point.radius = r;  // a flat wall
            point.key = tm.key | (static_cast<std::uint64_t>(k) << 56);
            points.push_back(WallPoint{tm.wall, point});
          }
        }
        // The previous springs are read from a copy; the new ones replace them.
        old.assign(springs.begin(), springs.end());
        springs.clear();
        const KeyedSprings keyed{old.data(), old.size(), &springs};
        ContactAssembler<Law> contact(table.with_wall(world.template_index[i]), ctx.dt);
        if (!cluster) {
          // A sphere: every touch adds.
          contact.begin_group(GroupRule::kSum);
          for (const WallPoint& wp : points) contact.add(wp.point, keyed);
          contact.end_group();
        } else {
          // A cluster: per wall, in wall order, the mean (or sum) over its contact points (eqs. 3-4).
          std::stable_sort(points.begin(), points.end(),
                           [](const WallPoint& x, const WallPoint& y) { return x.wall < y.wall; });
          for (std::size_t first = 0; first < points.size();) {
            contact.begin_group(cluster_rule);
            std::size_t next = first;
            for (; next < points.size() && points[next].wall == points[first].wall; ++next)
              contact.add(points[next].point, keyed);
            contact.end_group();
            first = next;
          }
        }
        out.slots[i] = contact.on_b();
      }
    });
  }
};

}  // namespace

LawKernels sphere_wall_kernels() {
  return law_kernels<SphereWall>();
}

}  // namespace polydem
