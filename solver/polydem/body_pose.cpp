#include "polydem/body_pose.hpp"

#include <atomic>

namespace polydem {

namespace {

// Body i's vertices posed at its position and orientation, into out[0 .. vertex count).
void pose_vertices(const World& w, const ShapeTemplate& t, std::size_t i, Vec3* out) {
  const Mat3 r = w.orientation[i].toRotationMatrix();
  const std::vector<Vec3>& local = t.polyhedron->vertices();
  for (std::size_t k = 0; k < local.size(); ++k) out[k] = w.position[i] + r * local[k];
}

void pose_elements(World& w, const ShapeTemplate& t, std::size_t i) {
  const Mat3 r = w.orientation[i].toRotationMatrix();
  const std::uint32_t first = w.element_begin[i];
  for (std::size_t k = 0; k < t.sphere_centers.size(); ++k) {
    const Vec3& c = t.sphere_centers[k];
    // A sub-sphere at the centre of mass sits exactly at the position (a single-sphere cluster then
    // matches a sphere bit for bit).
    w.element_position[first + k] = c.isZero(0.0) ? w.position[i] : Vec3(w.position[i] + r * c);
  }
}

}  // namespace

void assign_poses(World& w, const std::vector<ShapeTemplate>& templates) {
  w.element_begin.assign(w.body_count(), kNoElements);
  w.vertex_begin.assign(w.body_count(), kNoElements);
  std::uint32_t next = 0, next_vertex = 0;
  for (std::size_t i = 0; i < w.body_count(); ++i) {
    const ShapeTemplate& t = templates[w.template_index[i]];
    if (w.kind[i] == ShapeKind::kPolyhedron) {
      w.vertex_begin[i] = next_vertex;
      next_vertex += static_cast<std::uint32_t>(t.polyhedron->vertex_count());
    } else if (w.kind[i] == ShapeKind::kCluster) {
      w.element_begin[i] = next;
      next += static_cast<std::uint32_t>(t.sphere_centers.size());
    }
  }
  w.element_position.resize(next);
  w.vertex_position.resize(next_vertex);
  // Not posed yet: pose_bodies follows.
  w.vertex_stale.assign(w.body_count(), 1);
}

void pose_bodies(World& w, const std::vector<ShapeTemplate>& templates, const Parallelism& parallel) {
  if (w.element_position.empty() && w.vertex_position.empty()) return;  // spheres only: not even a dispatch
  parallel.parallel_for(w.body_count(), 256, [&](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) {
      const ShapeTemplate& t = templates[w.template_index[i]];
      if (w.kind[i] == ShapeKind::kCluster) {
        pose_elements(w, t, i);
      } else if (w.kind[i] == ShapeKind::kPolyhedron) {
        pose_vertices(w, t, i, w.vertex_position.data() + w.vertex_begin[i]);
        w.vertex_stale[i] = 0;
      }
    }
  });
}

void pose_clusters(World& w, const std::vector<ShapeTemplate>& templates, const Parallelism& parallel) {
  if (w.element_position.empty()) return;
  parallel.parallel_for(w.body_count(), 256, [&](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i)
      if (w.kind[i] == ShapeKind::kCluster && !w.asleep[i])
        pose_elements(w, templates[w.template_index[i]], i);
  });
}

std::size_t pose_polyhedra(World& w, const std::vector<ShapeTemplate>& templates, const NeighbourLists& lists,
                           const Parallelism& parallel) {
  if (w.vertex_position.empty()) return 0;
  // Lists of other body arrays (never expected: every change of the arrays invalidates them) pose all.
  const bool lists_fit =
      lists.pair_offset.size() == w.body_count() + 1 && lists.wall_offset.size() == w.body_count() + 1;
  std::atomic<std::size_t> posed{0};
  parallel.parallel_for(w.body_count(), 256, [&](std::size_t begin, std::size_t end) {
    std::size_t count = 0;
    for (std::size_t i = begin; i < end; ++i) {
      if (w.kind[i] != ShapeKind::kPolyhedron) continue;
      const bool in_reach = !lists_fit || lists.pair_offset[i + 1] > lists.pair_offset[i] ||
                            lists.wall_offset[i + 1] > lists.wall_offset[i];
      if (!in_reach) {
        w.vertex_stale[i] = 1;
        continue;
      }
      // A sleeping body has not moved since it was last posed, unless it was stale then.
      if (w.asleep[i] && !w.vertex_stale[i]) continue;
      pose_vertices(w, templates[w.template_index[i]], i, w.vertex_position.data() + w.vertex_begin[i]);
      w.vertex_stale[i] = 0;
      ++count;
    }
    posed += count;
  });
  return posed;
}

PolyhedronView polyhedron_view(const World& w, const ShapeTemplate& shape, std::size_t i) {
  PolyhedronView v;
  v.shape = shape.polyhedron.get();
  v.position = w.position[i];
  v.rotation = w.orientation[i].toRotationMatrix();
  v.vertices = std::span<const Vec3>(w.vertex_position.data() + w.vertex_begin[i],
                                     static_cast<std::size_t>(v.shape->vertex_count()));
  return v;
}

std::span<const Vec3> current_vertices(const World& w, const ShapeTemplate& shape, std::size_t i,
                                       std::vector<Vec3>& scratch) {
  const auto n = static_cast<std::size_t>(shape.polyhedron->vertex_count());
  if (!w.vertex_stale[i]) return {w.vertex_position.data() + w.vertex_begin[i], n};
  scratch.resize(n);
  pose_vertices(w, shape, i, scratch.data());
  return {scratch.data(), n};
}

}  // namespace polydem
