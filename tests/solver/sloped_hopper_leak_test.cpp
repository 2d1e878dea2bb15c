// A dense fill drained through the sloped hoppers (designs 3-6): no body leaves the hopper volume other
// than through the orifice. Checked at every step: every body whose centre is above the orifice plane is
// inside every wall plane of the hopper by at least half its radius (the overlap guard stops a run at a
// quarter), so none has passed through a wall or the seam between the sloped walls and the box; every
// body crossing the orifice plane does so within the opening, not past its rim; nothing crosses before
// the gate opens; and the mass ledger holds exactly (in hopper + discharged = initial) at every step.
// Polyhedra meet the walls through prisms (solver/DESIGN.md), so they get their own, long, case: set
// POLYDEM_LONG_TESTS=1 to run it.
#include <gtest/gtest.h>

#include <cstdlib>
#include <iostream>
#include <map>

#include "polydem/hopper_geometry.hpp"
#include "test_scenes.hpp"

namespace polydem {
namespace {

struct Leaks {
  int bodies = 0;
  std::int64_t discharged = 0;
  int outside_walls = 0;      // centre above the orifice plane but less than r/2 inside a wall plane
  int outside_opening = 0;    // crossed the orifice plane outside the opening
  int before_gate = 0;        // crossed the orifice plane before the gate started to open
  int ledger_violations = 0;  // steps at which in hopper + discharged != initial
};

// missing_wall: a wall taken out of the scene, to show that the check sees a leak.
Leaks drain(int design, const std::vector<std::string>& overrides, const std::string& missing_wall = "") {
  Scene scene = load_scene(
      std::string(POLYDEM_SOURCE_DIR) + "/hoppers/design" + std::to_string(design) + ".cfg", overrides);
  std::erase_if(scene.walls, [&](const Wall& w) { return w.name == missing_wall; });
  // The hopper's own planes, rebuilt from the design numbers.
  HopperDesign d;
  d.hopper_angle_deg = design <= 2 ? 0.0 : design <= 4 ? 30.0 : 60.0;
  d.orifice_width = d.orifice_depth = design % 2 == 1 ? 0.15 : 0.125;
  const HopperGeometry geometry = build_hopper(d, "test");
  std::vector<HalfSpace> walls;  // every interior plane except the orifice plane and the open top
  for (const HalfSpace& h : geometry.interior) {
    if (h.normal.z() != -1.0 && h.normal.z() != 1.0) walls.push_back(h);
  }
  const double a = d.orifice_width / 2.0, b = d.orifice_depth / 2.0;

  Solver solver(scene, 2);
  const World& w = solver.world();
  Leaks leaks;
  leaks.bodies = static_cast<int>(w.body_count());
  std::map<BodyId, double> last_z;
  while (w.time < scene.end_time - 0.5 * scene.time_step) {
    solver.step();
    const HopperMass m = solver.hopper_mass();
    if (m.in_hopper_ng + m.discharged_ng != w.initial_mass_ng) ++leaks.ledger_violations;
    for (std::size_t i = 0; i < w.body_count(); ++i) {
      const Vec3& x = w.position[i];
      if (x.z() >= 0.0) {
        for (const HalfSpace& h : walls) {
          if (h.signed_distance(x) > -0.5 * w.radius[i]) {
            ++leaks.outside_walls;
            break;
          }
        }
      }
      const auto it = last_z.find(w.id[i]);
      if (it != last_z.end() && it->second >= 0.0 && x.z() < 0.0) {
        if (std::abs(x.x()) >= a || std::abs(x.y()) >= b) ++leaks.outside_opening;
        if (w.time < scene.probe.gate_open_start) ++leaks.before_gate;
      }
      last_z[w.id[i]] = x.z();
    }
  }
  leaks.discharged = solver.hopper_mass().bodies_discharged;
  return leaks;
}

void expect_no_leak(int design, const std::vector<std::string>& overrides, int min_discharged) {
  const Leaks l = drain(design, overrides);
  std::cout << "design " << design << ": " << l.bodies << " bodies, " << l.discharged << " discharged\n";
  EXPECT_GE(l.discharged, min_discharged) << "the test must see a real discharge";
  EXPECT_EQ(l.outside_walls, 0);
  EXPECT_EQ(l.outside_opening, 0);
  EXPECT_EQ(l.before_gate, 0);
  EXPECT_EQ(l.ledger_violations, 0);
}

// 1.5 kg of spheres (193), packed into the pyramid against the seams, settle and drain.
std::vector<std::string> spheres() {
  return {"fill.mass=1.5", "hopper.gate_open_start=0.4", "hopper.gate_open_end=0.45", "time.end_time=1.1"};
}

TEST(SlopedHopperLeak, SpheresDrainOnlyThroughTheOrificeOfDesign3) {
  expect_no_leak(3, spheres(), 100);
}
TEST(SlopedHopperLeak, SpheresDrainOnlyThroughTheOrificeOfDesign4) {
  expect_no_leak(4, spheres(), 100);
}
TEST(SlopedHopperLeak, SpheresDrainOnlyThroughTheOrificeOfDesign5) {
  expect_no_leak(5, spheres(), 100);
}
TEST(SlopedHopperLeak, SpheresDrainOnlyThroughTheOrificeOfDesign6) {
  expect_no_leak(6, spheres(), 100);
}

TEST(SlopedHopperLeak, TheCheckSeesBodiesLeaveThroughAMissingWall) {
  const Leaks l = drain(
      5, {"fill.mass=0.5", "hopper.gate_open_start=0.5", "hopper.gate_open_end=0.55", "time.end_time=0.3"},
      "slope_x_plus");
  EXPECT_GT(l.outside_walls, 0);
  EXPECT_GT(l.outside_opening, 0);
  EXPECT_GT(l.before_gate, 0);
  EXPECT_EQ(l.ledger_violations, 0) << "the ledger counts what left, whichever way";
}

TEST(SlopedHopperLeak, ClustersDrainOnlyThroughTheOrificeOfDesign5) {
  expect_no_leak(5,
                 {"particles.shape=cls2", "fill.mass=0.4", "hopper.gate_open_start=0.35",
                  "hopper.gate_open_end=0.4", "time.end_time=0.8"},
                 30);
}

TEST(SlopedHopperLeak, CubesDrainOnlyThroughTheOrificeOfDesign5) {
  if (std::getenv("POLYDEM_LONG_TESTS") == nullptr) GTEST_SKIP() << "set POLYDEM_LONG_TESTS=1 (minutes)";
  expect_no_leak(5,
                 {"particles.shape=ps3", "fill.mass=0.3", "hopper.gate_open_start=0.35",
                  "hopper.gate_open_end=0.4", "time.end_time=0.9"},
                 30);
}

}  // namespace
}  // namespace polydem
