#include "polydem/hopper_geometry.hpp"

#include <cmath>

namespace polydem {

namespace {

using Polygon = std::vector<Vec3>;

// Sutherland-Hodgman: keeps the part of a convex polygon with plane.signed_distance <= 0.
Polygon clip(const Polygon& poly, const HalfSpace& plane) {
  Polygon out;
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const Vec3& a = poly[i];
    const Vec3& b = poly[(i + 1) % poly.size()];
    const double da = plane.signed_distance(a), db = plane.signed_distance(b);
    if (da <= 0.0) out.push_back(a);
    if ((da < 0.0 && db > 0.0) || (da > 0.0 && db < 0.0)) out.push_back(a + (b - a) * (da / (da - db)));
  }
  return out;
}

// The face of the convex interior lying on `planes[face]`, as a polygon wound with the inward normal.
Polygon face_polygon(const std::vector<HalfSpace>& planes, std::size_t face, double extent) {
  const Vec3 n = planes[face].normal;
  const Vec3 u = n.unitOrthogonal();
  const Vec3 v = n.cross(u);
  const Vec3 c = n * planes[face].offset;
  // Wound clockwise about the outward normal, i.e. counter-clockwise about the inward one.
  Polygon poly = {c + extent * (u + v), c + extent * (u - v), c + extent * (-u - v), c + extent * (-u + v)};
  for (std::size_t k = 0; k < planes.size() && poly.size() >= 3; ++k) {
    if (k != face) poly = clip(poly, planes[k]);
  }
  return poly;
}

Wall polygon_wall(const std::string& name, const Polygon& poly, const std::string& label) {
  std::vector<std::array<int, 3>> tris;
  for (int i = 1; i + 1 < static_cast<int>(poly.size()); ++i) tris.push_back({0, i, i + 1});
  return build_wall(name, poly, tris, label);
}

}  // namespace

HopperGeometry build_hopper(const HopperDesign& d, const std::string& label) {
  HopperGeometry geo;
  const double a = d.orifice_width / 2.0, b = d.orifice_depth / 2.0;
  const double wx = d.width / 2.0, wy = d.depth / 2.0;
  const double tan_alpha = std::tan(d.hopper_angle_deg * kPi / 180.0);
  const bool sloped = d.hopper_angle_deg > 0.0;
  geo.section_height = sloped ? std::max(wx - a, wy - b) * tan_alpha : 0.0;
  geo.floor_z = 0.0;
  geo.top_z = geo.section_height + d.height;

  std::vector<HalfSpace> planes = {
      {Vec3(1, 0, 0), wx}, {Vec3(-1, 0, 0), wx}, {Vec3(0, 1, 0), wy}, {Vec3(0, -1, 0), wy}};
  if (sloped) {
    // Wall through the orifice edge x = a, z = 0 rising at alpha: z >= (x - a) tan(alpha).
    const double s = std::sin(d.hopper_angle_deg * kPi / 180.0),
                 c = std::cos(d.hopper_angle_deg * kPi / 180.0);
    planes.push_back({Vec3(s, 0, -c), a * s});
    planes.push_back({Vec3(-s, 0, -c), a * s});
    planes.push_back({Vec3(0, s, -c), b * s});
    planes.push_back({Vec3(0, -s, -c), b * s});
  }
  const std::size_t walls_end = planes.size();
  planes.push_back({Vec3(0, 0, -1), 0.0});       // orifice plane
  planes.push_back({Vec3(0, 0, 1), geo.top_z});  // open top
  geo.interior = planes;

  const double extent = 4.0 * (d.width + d.depth + geo.top_z);
  static const char* names[] = {"wall_x_plus",  "wall_x_minus",  "wall_y_plus",  "wall_y_minus",
                                "slope_x_plus", "slope_x_minus", "slope_y_plus", "slope_y_minus"};
  for (std::size_t k = 0; k < walls_end; ++k) {
    const Polygon poly = face_polygon(planes, k, extent);
    if (poly.size() >= 3) geo.walls.push_back(polygon_wall(names[k], poly, label));
  }

  if (!sloped) {
    // Flat floor with a rectangular hole: four trapezoids between the outer rim and the orifice.
    std::vector<Vec3> v = {{-wx, -wy, 0}, {wx, -wy, 0}, {wx, wy, 0}, {-wx, wy, 0},
                           {-a, -b, 0},   {a, -b, 0},   {a, b, 0},   {-a, b, 0}};
    std::vector<std::array<int, 3>> tris;
    for (int k = 0; k < 4; ++k) {
      const int o0 = k, o1 = (k + 1) % 4, i0 = 4 + k, i1 = 4 + (k + 1) % 4;
      tris.push_back({o0, o1, i1});
      tris.push_back({o0, i1, i0});
    }
    geo.walls.push_back(build_wall("floor", v, tris, label));
  }

  const double ga = a + d.gate_margin, gb = b + d.gate_margin, gz = -d.gate_gap;
  Wall gate = build_wall("gate", {{-ga, -gb, gz}, {ga, -gb, gz}, {ga, gb, gz}, {-ga, gb, gz}},
                         {{0, 1, 2}, {0, 2, 3}}, label);
  gate.motion.start_time = d.gate_open_start;
  gate.motion.end_time = d.gate_open_end;
  gate.motion.displacement = Vec3(2.0 * ga, 0.0, 0.0);
  geo.walls.push_back(std::move(gate));
  return geo;
}

}  // namespace polydem
