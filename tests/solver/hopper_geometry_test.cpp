// The hopper's walls as built for each angle: where the pyramid sits, that the walls close the
// interior with no seam (every open edge of one wall is an edge of exactly one other wall, or lies on
// the orifice rim or the open top), that their normals face the interior, and what the gate covers.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <string>
#include <vector>

#include "polydem/hopper_geometry.hpp"

namespace polydem {
namespace {

constexpr double kTol = 1e-12;  // m: the walls are built in double precision from the same planes

const Wall& wall_named(const HopperGeometry& g, const std::string& name) {
  const auto it = std::find_if(g.walls.begin(), g.walls.end(), [&](const Wall& w) { return w.name == name; });
  if (it == g.walls.end()) throw std::runtime_error("no wall " + name);
  return *it;
}

double max_z(const Wall& w) {
  double z = -1e300;
  for (const Vec3& v : w.vertices) z = std::max(z, v.z());
  return z;
}

struct Segment {
  Vec3 p, q;
  std::string wall;
};

// Edges used by one triangle only of their wall: the wall's outline.
std::vector<Segment> outline(const Wall& w) {
  std::map<int, int> uses;
  std::map<int, std::pair<int, int>> ends;
  for (std::size_t t = 0; t < w.triangles.size(); ++t) {
    for (int k = 0; k < 3; ++k) {
      const int e = w.edges[t][k];
      ++uses[e];
      ends[e] = {w.triangles[t][k], w.triangles[t][(k + 1) % 3]};
    }
  }
  std::vector<Segment> out;
  for (const auto& [e, n] : uses) {
    if (n == 1) out.push_back({w.vertices[ends[e].first], w.vertices[ends[e].second], w.name});
  }
  return out;
}

bool same_segment(const Segment& a, const Segment& b) {
  return ((a.p - b.p).norm() < kTol && (a.q - b.q).norm() < kTol) ||
         ((a.p - b.q).norm() < kTol && (a.q - b.p).norm() < kTol);
}

class HopperAngle : public ::testing::TestWithParam<double> {};
class SlopedHopper : public ::testing::TestWithParam<double> {};

TEST_P(SlopedHopper, PyramidHeightsFollowFromTheAngle) {
  HopperDesign d;
  d.hopper_angle_deg = GetParam();
  const HopperGeometry g = build_hopper(d, "test");
  const double t = std::tan(d.hopper_angle_deg * kPi / 180.0);
  // The x walls climb from the orifice edge (0.075 m) to the box wall (0.2 m), the y walls from
  // 0.075 m to 0.1 m: 0.125 tan(alpha) and 0.025 tan(alpha), i.e. 0.0722/0.0144 m at 30 deg and
  // 0.2165/0.0433 m at 60 deg. The box walls stand on top, H = 1 m high.
  EXPECT_NEAR(g.section_height, 0.125 * t, kTol);
  EXPECT_NEAR(g.top_z, 0.125 * t + d.height, kTol);
  EXPECT_NEAR(max_z(wall_named(g, "slope_x_plus")), 0.125 * t, kTol);
  EXPECT_NEAR(max_z(wall_named(g, "slope_y_minus")), 0.025 * t, kTol);
  double box_bottom = 1e300;
  for (const Vec3& v : wall_named(g, "wall_x_minus").vertices) box_bottom = std::min(box_bottom, v.z());
  EXPECT_NEAR(box_bottom, 0.125 * t, kTol);
  for (const Vec3& v : wall_named(g, "wall_y_plus").vertices) box_bottom = std::min(box_bottom, v.z());
  EXPECT_NEAR(box_bottom, 0.025 * t, kTol);
}

TEST_P(HopperAngle, WallsCloseTheInteriorWithNoSeam) {
  HopperDesign d;
  d.hopper_angle_deg = GetParam();
  const HopperGeometry g = build_hopper(d, "test");
  const double a = d.orifice_width / 2, b = d.orifice_depth / 2;
  std::vector<Segment> edges;
  for (const Wall& w : g.walls) {
    if (w.name == "gate") continue;
    for (const Segment& s : outline(w)) edges.push_back(s);
  }
  double rim = 0.0, top = 0.0;
  for (const Segment& s : edges) {
    const bool on_rim = std::abs(s.p.z()) < kTol && std::abs(s.q.z()) < kTol &&
                        std::max(std::abs(s.p.x()), std::abs(s.q.x())) < a + kTol &&
                        std::max(std::abs(s.p.y()), std::abs(s.q.y())) < b + kTol;
    const bool on_top = std::abs(s.p.z() - g.top_z) < kTol && std::abs(s.q.z() - g.top_z) < kTol;
    int shared = 0;
    for (const Segment& o : edges) shared += o.wall != s.wall && same_segment(s, o);
    if (on_rim) {
      rim += (s.q - s.p).norm();
      EXPECT_EQ(shared, 0) << s.wall;
    } else if (on_top) {
      top += (s.q - s.p).norm();
    } else {
      EXPECT_EQ(shared, 1) << s.wall << " edge (" << s.p.transpose() << ") - (" << s.q.transpose()
                           << ") is not the edge of exactly one other wall";
    }
  }
  // The open edges at z = 0 are exactly the orifice's outline, those at the top the box's.
  EXPECT_NEAR(rim, 4 * (a + b), 1e-12);
  EXPECT_NEAR(top, 2 * (d.width + d.depth), 1e-12);
}

TEST_P(HopperAngle, WallVerticesLieOnTheInteriorAndNormalsFaceIt) {
  HopperDesign d;
  d.hopper_angle_deg = GetParam();
  const HopperGeometry g = build_hopper(d, "test");
  const Vec3 inside(0.0, 0.0, 0.5 * g.top_z);
  for (const Wall& w : g.walls) {
    if (w.name == "gate") continue;
    for (const Vec3& v : w.vertices) {
      double worst = -1e300;
      for (const HalfSpace& h : g.interior) worst = std::max(worst, h.signed_distance(v));
      EXPECT_NEAR(worst, 0.0, kTol) << w.name;
    }
    for (std::size_t t = 0; t < w.triangles.size(); ++t) {
      EXPECT_GT(w.normals[t].dot(inside - w.vertices[w.triangles[t][0]]), 0.0) << w.name;
    }
  }
}

TEST_P(HopperAngle, GateCoversTheOrificeAndSlidesClear) {
  HopperDesign d;
  d.hopper_angle_deg = GetParam();
  const HopperGeometry g = build_hopper(d, "test");
  const Wall& gate = g.walls.back();
  ASSERT_EQ(gate.name, "gate");
  const double ga = d.orifice_width / 2 + d.gate_margin, gb = d.orifice_depth / 2 + d.gate_margin;
  for (const Vec3& v : gate.vertices) {
    EXPECT_NEAR(std::abs(v.x()), ga, kTol);
    EXPECT_NEAR(std::abs(v.y()), gb, kTol);
    EXPECT_NEAR(v.z(), -d.gate_gap, kTol);
  }
  EXPECT_EQ(gate.motion.offset(d.gate_open_start), Vec3::Zero());
  EXPECT_NEAR(gate.motion.offset(d.gate_open_end).x(), 2 * ga,
              kTol);  // its -x edge reaches +x edge of the hole
  EXPECT_EQ(gate.normals[0], Vec3::UnitZ());
}

INSTANTIATE_TEST_SUITE_P(Angles, HopperAngle, ::testing::Values(0.0, 15.0, 30.0, 45.0, 60.0, 75.0));
INSTANTIATE_TEST_SUITE_P(Angles, SlopedHopper, ::testing::Values(15.0, 30.0, 45.0, 60.0, 75.0));

TEST(HopperGeometry, FlatBottomHasAFloorWithTheOrificeSlopedHasNone) {
  HopperDesign d;
  const HopperGeometry flat = build_hopper(d, "test");
  EXPECT_EQ(flat.section_height, 0.0);
  EXPECT_NO_THROW(wall_named(flat, "floor"));
  EXPECT_THROW(wall_named(flat, "slope_x_plus"), std::runtime_error);
  d.hopper_angle_deg = 30.0;
  const HopperGeometry sloped = build_hopper(d, "test");
  EXPECT_THROW(wall_named(sloped, "floor"), std::runtime_error);
  EXPECT_EQ(sloped.walls.size(), 9u);  // 4 box walls, 4 slopes, the gate
}

}  // namespace
}  // namespace polydem
