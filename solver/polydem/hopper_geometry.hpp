// The hopper of Hoehner et al. (2012, 4): a rectangular box W x D x H above a hopper section whose four
// walls slope at alpha from the horizontal down to a square orifice in the plane z = 0 (alpha = 0 is the
// flat-bottom bin), closed by a gate plate below the orifice that slides open in +x.
//
// Fig. 7 of the paper is lost; we assume a pyramidal frustum (all four walls at alpha) and H measured
// above the hopper section (docs/hoehner2012.md, Hoppers). The interior is convex, so it is described exactly
// by half-spaces, which the fill uses to place bodies.
#pragma once

#include <string>
#include <vector>

#include "polydem/types.hpp"
#include "polydem/wall_mesh.hpp"

namespace polydem {

struct HopperDesign {
  double width = 0.4;             // W, m (x)
  double depth = 0.2;             // D, m (y)
  double height = 1.0;            // H, m: height of the vertical box walls
  double hopper_angle_deg = 0.0;  // alpha, degrees from the horizontal
  double orifice_width = 0.15;    // m (x)
  double orifice_depth = 0.15;    // m (y)
  double gate_open_start = 1.0;   // s
  double gate_open_end = 1.2;     // s
  double gate_gap = 5e-4;         // m: gate plate sits this far below the orifice plane
  double gate_margin = 0.01;      // m: gate overlaps the orifice by this much on each side
};

// A plane n.x <= offset bounding the hopper's interior (n points outward).
struct HalfSpace {
  Vec3 normal;
  double offset;
  double signed_distance(const Vec3& x) const { return normal.dot(x) - offset; }
};

struct HopperGeometry {
  std::vector<Wall> walls;  // side walls, floor or sloped walls, gate (last)
  std::vector<HalfSpace> interior;
  double floor_z = 0.0;         // orifice plane
  double top_z = 0.0;           // top of the box walls
  double section_height = 0.0;  // height of the sloped section
};

HopperGeometry build_hopper(const HopperDesign& design, const std::string& label);

}  // namespace polydem
