// Every shipped hopper design (hoppers/design1.cfg ... design6.cfg) loads and fills 15 kg of every shape
// of the study with the defaults: the body count is round(15 kg / body mass), every body starts inside
// the hopper clear of the walls, what the lattice cannot hold is poured before the gate opens, and the
// geometry is the design's (angle, orifice). A loader test: nothing is run.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <tuple>

#include "polydem/hopper_geometry.hpp"
#include "polydem/scene_loader.hpp"

namespace polydem {
namespace {

struct Design {
  int number;
  double angle_deg;
  double orifice;  // m, square side
};

// Paper 4 and 5.2-5.4; the 5d orifice of designs 2, 4 and 6 is our estimate (the paper's table is lost).
constexpr Design kDesigns[] = {{1, 0.0, 0.15},   {2, 0.0, 0.125}, {3, 30.0, 0.15},
                               {4, 30.0, 0.125}, {5, 60.0, 0.15}, {6, 60.0, 0.125}};
const char* const kShapes[] = {"sphere", "cls1", "cls2", "cls3", "ps1", "ps2", "ps3"};

class DesignFile : public ::testing::TestWithParam<std::tuple<int, int>> {};

TEST_P(DesignFile, FillsFifteenKilogramsOfTheShape) {
  const Design& design = kDesigns[std::get<0>(GetParam())];
  const std::string shape = kShapes[std::get<1>(GetParam())];
  const std::string file =
      std::string(POLYDEM_SOURCE_DIR) + "/hoppers/design" + std::to_string(design.number) + ".cfg";
  const Scene scene = load_scene(file, {"particles.shape=" + shape});
  ASSERT_EQ(scene.templates.size(), 1u);
  const ShapeTemplate& t = scene.templates[0];

  std::size_t poured = 0;
  for (const InsertionBatch& b : scene.insertions) poured += b.bodies.size();
  const std::size_t wanted = static_cast<std::size_t>(std::llround(15.0 / t.mass));
  EXPECT_EQ(scene.bodies.size() + poured, wanted) << shape;
  EXPECT_NEAR((scene.bodies.size() + poured) * t.mass, 15.0, t.mass);
  if (poured > 0) {
    EXPECT_EQ(scene.insertion_deadline, 1.0) << "every batch in before the gate opens";
  }
  EXPECT_EQ(scene.probe.gate_open_start, 1.0);
  EXPECT_EQ(scene.probe.gate_open_end, 1.2);
  EXPECT_EQ(scene.end_time, 20.0);
  EXPECT_TRUE(scene.stop.enabled);

  // The design's geometry, built independently from the numbers above.
  HopperDesign d;
  d.hopper_angle_deg = design.angle_deg;
  d.orifice_width = d.orifice_depth = design.orifice;
  const HopperGeometry geometry = build_hopper(d, "test");
  ASSERT_EQ(scene.walls.size(), geometry.walls.size());
  for (std::size_t w = 0; w < geometry.walls.size(); ++w) {
    EXPECT_EQ(scene.walls[w].name, geometry.walls[w].name);
    ASSERT_EQ(scene.walls[w].vertices.size(), geometry.walls[w].vertices.size());
    for (std::size_t v = 0; v < geometry.walls[w].vertices.size(); ++v)
      EXPECT_EQ(scene.walls[w].vertices[v], geometry.walls[w].vertices[v]) << scene.walls[w].name;
  }
  // Every body, on the lattice or waiting to be poured, starts inside the hopper and clear of its walls.
  auto inside = [&](const BodyInit& b) {
    for (const HalfSpace& h : geometry.interior) {
      if (h.signed_distance(b.position) > -t.bounding_radius) return false;
    }
    return true;
  };
  std::size_t outside = 0;
  for (const BodyInit& b : scene.bodies) outside += inside(b) ? 0 : 1;
  for (const InsertionBatch& batch : scene.insertions) {
    for (const BodyInit& b : batch.bodies) outside += inside(b) ? 0 : 1;
  }
  EXPECT_EQ(outside, 0u);
}

std::string name(const ::testing::TestParamInfo<std::tuple<int, int>>& info) {
  return "design" + std::to_string(kDesigns[std::get<0>(info.param)].number) + "_" +
         kShapes[std::get<1>(info.param)];
}

INSTANTIATE_TEST_SUITE_P(EveryDesignAndShape, DesignFile,
                         ::testing::Combine(::testing::Range(0, 6), ::testing::Range(0, 7)), name);

}  // namespace
}  // namespace polydem
