#include "polydem/sphere_wall.hpp"

#include <algorithm>
#include <cmath>

#include "polydem/contact_law.hpp"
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

// Rules 1 and the feature keys: the nearest point per facet of every candidate triangle touching the
// sphere (p, r). Returns the number of touches written.
int find_touches(const World& world, const std::vector<Wall>& walls, const NeighbourLists& lists,
                 std::size_t i, const Vec3& p, double r, Touch* touches) {
  int count = 0;
  for (std::uint32_t k = lists.wall_offset[i]; k < lists.wall_offset[i + 1]; ++k) {
    const WallTriangleRef ref = lists.wall_refs[k];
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

struct SphereWall {
  template <class Law>
  static void collide(World& world, const StepContext& ctx, KernelOutput& result) {
    const std::vector<Wall>& walls = ctx.scene.walls;
    const std::vector<ShapeTemplate>& templates = ctx.scene.templates;
    const NeighbourLists& lists = ctx.lists;
    const ContactTable<Law>& table = ctx.tables.get<Law>();
    const MultiContact mode = ctx.scene.multi_contact;
    const double dt = ctx.dt;
    BodyContribution* out = result.slots;
    OverlapGuard& guard = result.guard;
    const std::size_t n = world.body_count();
    const double max_fraction = guard.max_fraction();
    ctx.parallel.parallel_for(n, 128, [&](std::size_t begin, std::size_t end) {
      thread_local PointSprings old;
      for (std::size_t i = begin; i < end; ++i) {
        if (world.kind[i] == ShapeKind::kPolyhedron) continue;  // polyhedron_wall.cpp
        PointSprings& springs = world.contacts.wall[i].springs;
        const std::uint32_t cand_begin = lists.wall_offset[i], cand_end = lists.wall_offset[i + 1];
        if (cand_begin == cand_end && springs.empty()) {
          out[i] = BodyContribution{Vec3::Zero(), Vec3::Zero()};
          continue;
        }
        const ShapeTemplate& shape = templates[world.template_index[i]];
        const bool cluster = world.kind[i] == ShapeKind::kCluster;
        const typename Law::Coefficients& coeff = table.with_wall(world.template_index[i]);
        // The previous springs are read from a copy; the new ones replace them.
        old.assign(springs.begin(), springs.end());
        springs.clear();
        // Spheres: every touch adds. Clusters: per wall, the mean over its contact points (eqs. 3-4).
        Vec3 f = Vec3::Zero(), t = Vec3::Zero();
        Vec3 wall_force[kMaxWalls], wall_torque[kMaxWalls];
        int wall_contacts[kMaxWalls];
        if (cluster) std::fill_n(wall_contacts, walls.size(), 0);
        for (std::size_t k = 0; k < shape.sphere_radii.size(); ++k) {
          const bool at_center = shape.sphere_centers[k].isZero(0.0);
          const Vec3& p = cluster ? world.element_position[world.element_begin[i] + k] : world.position[i];
          const double r = shape.sphere_radii[k];
          const Vec3 velocity =
              at_center ? world.velocity[i]
                        : Vec3(world.velocity[i] + world.angular_velocity[i].cross(p - world.position[i]));
          Touch touches[32];
          const int count = find_touches(world, walls, lists, i, p, r, touches);
          for (int m = 0; m < count; ++m) {
            const Touch& tm = touches[m];
            if (shadowed(walls, touches, count, m)) continue;
            const double dist = std::sqrt(tm.dist_sq);
            const Vec3 normal =
                dist > 1e-12 * r ? Vec3((p - tm.point) / dist) : walls[tm.wall].normals[tm.triangle];
            const double overlap = r - dist;
            if (overlap > max_fraction * r) guard.report(i);
            const std::uint64_t key = tm.key | (static_cast<std::uint64_t>(k) << 56);
            Vec3 spring = find_spring(old.data(), old.size(), key);
            const Vec3 v_contact = velocity + world.angular_velocity[i].cross(-r * normal);
            const Vec3 relative = v_contact - world.wall_velocity[tm.wall];
            Vec3 fc;
            Law::force(coeff, ContactKinematics{normal.data(), overlap, relative.data(), r}, spring.data(),
                       dt, fc.data());
            Vec3 tc = (-r * normal).cross(fc);
            springs.push_back(PointSpring{key, spring});
            if (!cluster) {
              f += fc;
              t += tc;
              continue;
            }
            if (!at_center) tc += (p - world.position[i]).cross(fc);
            int& c = wall_contacts[tm.wall];
            wall_force[tm.wall] = c == 0 ? fc : Vec3(wall_force[tm.wall] + fc);
            wall_torque[tm.wall] = c == 0 ? tc : Vec3(wall_torque[tm.wall] + tc);
            ++c;
          }
        }
        if (cluster) {
          for (std::size_t w = 0; w < walls.size(); ++w) {
            const int c = wall_contacts[w];
            if (c == 0) continue;
            if (mode == MultiContact::kMean && c > 1) {
              f += wall_force[w] * (1.0 / c);
              t += wall_torque[w] * (1.0 / c);
            } else {
              f += wall_force[w];
              t += wall_torque[w];
            }
          }
        }
        out[i] = BodyContribution{f, t};
      }
    });
  }
};

}  // namespace

LawKernels sphere_wall_kernels() {
  return law_kernels<SphereWall>();
}

}  // namespace polydem
