#include "polydem/body_pose.hpp"

namespace polydem {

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
}

void pose_bodies(World& w, const std::vector<ShapeTemplate>& templates, const Parallelism& parallel,
                 bool moved_only) {
  if (w.element_position.empty() && w.vertex_position.empty()) return;  // spheres only: not even a dispatch
  parallel.parallel_for(w.body_count(), 256, [&](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) {
      if (w.kind[i] == ShapeKind::kSphere || (moved_only && w.asleep[i])) continue;
      const ShapeTemplate& t = templates[w.template_index[i]];
      const Mat3 r = w.orientation[i].toRotationMatrix();
      if (w.kind[i] == ShapeKind::kCluster) {
        const std::uint32_t first = w.element_begin[i];
        for (std::size_t k = 0; k < t.sphere_centers.size(); ++k) {
          const Vec3& c = t.sphere_centers[k];
          // A sub-sphere at the centre of mass sits exactly at the position (a single-sphere cluster
          // then matches a sphere bit for bit).
          w.element_position[first + k] = c.isZero(0.0) ? w.position[i] : Vec3(w.position[i] + r * c);
        }
      } else {
        const std::uint32_t first = w.vertex_begin[i];
        const std::vector<Vec3>& local = t.polyhedron->vertices();
        for (std::size_t k = 0; k < local.size(); ++k)
          w.vertex_position[first + k] = w.position[i] + r * local[k];
      }
    }
  });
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

}  // namespace polydem
