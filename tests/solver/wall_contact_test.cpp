// Sphere-wall contact regions: faces, convex edges and corners push, shared edges of a flat facet count
// once, concave corners give one contact per face. And meshes read through VTK.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "polydem/error.hpp"
#include "test_scenes.hpp"

namespace polydem {
namespace {

namespace fs = std::filesystem;

Solver static_solver(Scene s) {
  s.gravity = Vec3::Zero();
  return Solver(std::move(s), 1);
}

TEST(WallContact, ConvexEdgePushesAlongTheEdgeNormal) {
  Scene s = test::sphere_scene();
  s.walls.push_back(build_wall("plate",
                               {{-0.05, -0.05, 0}, {0.05, -0.05, 0}, {0.05, 0.05, 0}, {-0.05, 0.05, 0}},
                               {{0, 1, 2}, {0, 2, 3}}, "test"));
  const double r = s.templates[0].radius;
  // Beyond the plate's +x edge, touching it from above and outside.
  const Vec3 edge_point(0.05, 0.01, 0);
  const Vec3 dir = Vec3(1, 0, 1).normalized();
  const double overlap = 1e-4;
  test::add_sphere(s, edge_point + (r - overlap) * dir);
  Solver solver = static_solver(s);
  const Vec3 f = solver.world().contact_force[0];
  EXPECT_NEAR(f.norm(), s.particle_wall.normal_stiffness * overlap, 1e-9);
  EXPECT_NEAR(f.normalized().dot(dir), 1.0, 1e-12);
}

TEST(WallContact, ConcaveCornerGivesOneContactPerFace) {
  Scene s = test::sphere_scene();
  s.walls.push_back(test::plane_wall(Vec3(0, 0, 0), Vec3::UnitZ(), 0.1, "floor"));
  s.walls.push_back(test::plane_wall(Vec3(0.1, 0, 0.1), -Vec3::UnitX(), 0.1, "side"));
  const double r = s.templates[0].radius, overlap = 1e-4;
  test::add_sphere(s, Vec3(0.1 - r + overlap, 0.03, r - overlap));
  Solver solver = static_solver(s);
  const Vec3 f = solver.world().contact_force[0];
  const double k = s.particle_wall.normal_stiffness;
  EXPECT_NEAR(f.x(), -k * overlap, 1e-9);
  EXPECT_NEAR(f.z(), k * overlap, 1e-9);
  EXPECT_NEAR(f.y(), 0.0, 1e-12);
}

TEST(WallContact, SpringSurvivesCrossingTrianglesOfOneFacet) {
  // A sphere sliding across the diagonal (y = -x) of a two-triangle floor keeps its tangential spring:
  // the contact is keyed by the facet, not by the triangle.
  Scene s = test::sphere_scene();
  s.walls.push_back(test::plane_wall(Vec3::Zero(), Vec3::UnitZ(), 0.1));
  s.particle_wall.friction = 0.05;
  const double r = s.templates[0].radius;
  const double rest = s.templates[0].mass * 9.81 / s.particle_wall.normal_stiffness;
  test::add_sphere(s, Vec3(-0.002, 0, r - rest), Vec3(0.05, 0, 0));
  Solver solver(s, 1);
  const World& w = solver.world();
  ASSERT_EQ(w.contacts.wall[0].springs.size(), 1u);
  const std::uint64_t key = w.contacts.wall[0].springs[0].key;
  for (int k = 0; k < 10000; ++k) {
    solver.step();
    ASSERT_EQ(w.contacts.wall[0].springs.size(), 1u) << "step " << k;
    ASSERT_EQ(w.contacts.wall[0].springs[0].key, key) << "step " << k;
  }
  EXPECT_GT(w.position[0].x(), 1e-3);  // it did cross the diagonal at x = 0
  EXPECT_GT(w.contacts.wall[0].springs[0].spring.norm(), 0.0);
}

TEST(WallMesh, ReadsStlThroughVtkAndWeldsVertices) {
  const fs::path p = fs::temp_directory_path() / ("polydem_square_" + std::to_string(::getpid()) + ".stl");
  std::ofstream(p) << "solid square\n"
                      "facet normal 0 0 1\n outer loop\n  vertex 0 0 0\n  vertex 1 0 0\n  vertex 1 1 0\n"
                      " endloop\nendfacet\n"
                      "facet normal 0 0 1\n outer loop\n  vertex 0 0 0\n  vertex 1 1 0\n  vertex 0 1 0\n"
                      " endloop\nendfacet\nendsolid square\n";
  const Wall w = read_wall_mesh(p.string(), "square", 0.5);
  EXPECT_EQ(w.vertices.size(), 4u);
  EXPECT_EQ(w.triangles.size(), 2u);
  EXPECT_EQ(w.facet_count, 1);
  EXPECT_EQ(w.edge_count, 5);
  double extent = 0;
  for (const Vec3& v : w.vertices) extent = std::max(extent, v.cwiseAbs().maxCoeff());
  EXPECT_DOUBLE_EQ(extent, 0.5);
  fs::remove(p);
}

TEST(WallMesh, BadMeshesAreNamed) {
  try {
    read_wall_mesh("/nonexistent/wall.stl", "x");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/wall.stl"), std::string::npos);
  }
  try {
    build_wall("w", {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}}, {{0, 1, 2}}, "degenerate.stl");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("degenerate.stl: triangle 0 is degenerate"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace polydem
