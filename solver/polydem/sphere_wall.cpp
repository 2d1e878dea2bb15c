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

}  // namespace

void collide_sphere_wall(World& world, const std::vector<Wall>& walls, const NeighbourLists& lists,
                         const ContactTable& table, double dt, const Parallelism& parallel,
                         std::vector<Vec3>& force, std::vector<Vec3>& torque, OverlapGuard& guard) {
  const std::size_t n = world.body_count();
  force.resize(n);
  torque.resize(n);
  const double max_fraction = guard.max_fraction();
  parallel.parallel_for(n, 128, [&](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) {
      Vec3 f = Vec3::Zero(), t = Vec3::Zero();
      WallSprings& springs = world.wall_springs[i];
      const std::uint32_t begin = lists.wall_offset[i], end = lists.wall_offset[i + 1];
      if (begin == end && springs.count == 0) {
        force[i] = f;
        torque[i] = t;
        continue;
      }
      const Vec3& p = world.position[i];
      const double r = world.radius[i];
      Touch touches[32];
      int count = 0;
      for (std::uint32_t k = begin; k < end; ++k) {
        const WallTriangleRef ref = lists.wall_refs[k];
        const Wall& wall = walls[ref.wall];
        const Vec3& offset = world.wall_offset[ref.wall];
        const auto& tri = wall.triangles[ref.triangle];
        const TrianglePoint cp = closest_point_on_triangle(p - offset, wall.vertices[tri[0]],
                                                           wall.vertices[tri[1]], wall.vertices[tri[2]]);
        const Vec3 q = cp.point + offset;
        const double dist_sq = (p - q).squaredNorm();
        if (dist_sq >= r * r) continue;
        // Rule 1: keep the nearest point per facet.
        const int facet = wall.facet[ref.triangle];
        int same = -1;
        for (int m = 0; m < count; ++m) {
          if (touches[m].wall == ref.wall && wall.facet[touches[m].triangle] == facet) same = m;
        }
        Touch touch{ref.wall, ref.triangle, cp.region, q, dist_sq, 0};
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

      WallSprings next;
      for (int m = 0; m < count; ++m) {
        const Touch& tm = touches[m];
        if (!is_face(tm)) {
          bool shadowed = false;
          // Rule 2: a face contact on a facet meeting at this feature wins.
          for (int o = 0; o < count && !shadowed; ++o) {
            shadowed = o != m && is_face(touches[o]) && touches[o].wall == tm.wall &&
                       feature_touches_facet(walls[tm.wall], tm, walls[tm.wall].facet[touches[o].triangle]);
          }
          // Rule 3: the same feature seen from another facet counts once.
          for (int o = 0; o < m && !shadowed; ++o) shadowed = touches[o].key == tm.key;
          if (shadowed) continue;
        }
        const double dist = std::sqrt(tm.dist_sq);
        const Wall& wall = walls[tm.wall];
        Vec3 normal;  // from the wall to the sphere
        if (dist > 1e-12 * r) {
          normal = (p - tm.point) / dist;
        } else {
          normal = wall.normals[tm.triangle];
        }
        const double overlap = r - dist;
        if (overlap > max_fraction * r) guard.report(i);
        Vec3 spring = Vec3::Zero();
        for (int s = 0; s < springs.count; ++s) {
          if (springs.items[s].key == tm.key) spring = springs.items[s].spring;
        }
        const Vec3 v_contact = world.velocity[i] + world.angular_velocity[i].cross(-r * normal);
        const Vec3 relative = v_contact - world.wall_velocity[tm.wall];
        Vec3 fc;
        contact_force(table.with_wall(world.template_index[i]), normal.data(), overlap, relative.data(),
                      spring.data(), dt, fc.data());
        f += fc;
        t += (-r * normal).cross(fc);
        if (next.count == kMaxWallContacts)
          throw SimulationError("body " + std::to_string(world.id[i]) + " has more than " +
                                std::to_string(kMaxWallContacts) + " wall contacts");
        next.items[next.count++] = WallSpring{tm.key, spring};
      }
      springs = next;
      force[i] = f;
      torque[i] = t;
    }
  });
}

}  // namespace polydem
