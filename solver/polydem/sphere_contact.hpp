// The contact point of two touching spheres, shared by the sphere-sphere kernel and the cluster kernel
// (whose contact parts are spheres), so a single-sphere cluster and a sphere emit the same point and
// compute the same bits.
#pragma once

#include <cmath>

#include "polydem/contact_assembler.hpp"

namespace polydem {

// Spheres (centre, radius) a and b: false when they do not touch. Otherwise the normal from a to b (the z
// axis for coincident centres), the overlap, the levers from each centre to the contact (r_a n and
// -r_b n) and R* = r_a r_b / (r_a + r_b). The caller adds each lever's offset from its body's centre of
// mass, if any, and the relative velocity.
inline bool sphere_touch(const Vec3& ca, double ra, const Vec3& cb, double rb, ForcePoint& out) {
  const double dx = cb.x() - ca.x(), dy = cb.y() - ca.y(), dz = cb.z() - ca.z();
  const double reach = ra + rb;
  const double dist_sq = dx * dx + dy * dy + dz * dz;
  if (dist_sq >= reach * reach) return false;
  const double dist = std::sqrt(dist_sq);
  const double inv = dist > 0.0 ? 1.0 / dist : 0.0;
  out.normal = Vec3(dx * inv, dy * inv, dist > 0.0 ? dz * inv : 1.0);
  out.overlap = reach - dist;
  out.lever_a = ra * out.normal;
  out.lever_b = -rb * out.normal;
  out.radius = ra * rb / reach;
  return true;
}

}  // namespace polydem
