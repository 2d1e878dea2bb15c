// Cubes (PS3) through the whole pipeline: scene loading, the hopper fill, determinism across thread counts
// through contacts, the gate, discharge and body removal, and frames that draw each cube as one
// VTK_POLYHEDRON cell.
#include <gtest/gtest.h>

#include <vtkCell.h>
#include <vtkCellData.h>
#include <vtkDataArray.h>
#include <vtkNew.h>
#include <vtkPoints.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLUnstructuredGridReader.h>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include "polydem/frame_writer.hpp"
#include "polydem/output_contract.hpp"
#include "test_scenes.hpp"

namespace polydem {
namespace {

namespace fs = std::filesystem;

// 0.15 kg of cubes (53 bodies, one layer on the hopper floor), the gate opening from 20 to 50 ms: by
// 0.18 s the bodies over the orifice have fallen through it and the first have reached the sink 0.1 m
// below, so contacts, the moving gate, discharge and removal all take part. About 5 s per run on one core.
std::vector<std::string> cube_hopper(double end_time) {
  return {"particles.shape=ps3",
          "fill.mass=0.15",
          "hopper.gate_open_start=0.02",
          "hopper.gate_open_end=0.05",
          "time.end_time=" + std::to_string(end_time),
          "output.frame_interval=0.01"};
}

TEST(PolyhedronHopper, LoadsTheCubeTemplate) {
  const Scene s = test::design1(cube_hopper(0.1));
  ASSERT_EQ(s.templates.size(), 1u);
  const ShapeTemplate& t = s.templates[0];
  EXPECT_EQ(t.kind, ShapeKind::kPolyhedron);
  ASSERT_TRUE(t.polyhedron);
  EXPECT_EQ(t.polyhedron->face_count(), 6);
  // Reading A: vertices on the 25 mm sphere, edge 25 mm / sqrt(3), m = 950 kg/m^3 * edge^3 = 2.857 g.
  const double edge = 0.025 / std::sqrt(3.0);
  EXPECT_NEAR(t.polyhedron->volume(), edge * edge * edge, 1e-12 * edge * edge * edge);
  EXPECT_NEAR(t.mass, 950.0 * edge * edge * edge, 1e-9 * t.mass);
  EXPECT_EQ(s.bodies.size(), static_cast<std::size_t>(std::llround(0.15 / t.mass)));
}

TEST(PolyhedronHopper, DeterministicForOneAndTwoThreads) {
  const double end_time = 0.18;
  const Scene scene = test::design1(cube_hopper(end_time));
  auto run = [&](int threads) {
    Solver solver(scene, threads);
    const long long steps = std::llround(end_time / scene.time_step);
    for (long long k = 0; k < steps; ++k) solver.step();
    const World& w = solver.world();
    // The run must have done what it is meant to cover.
    EXPECT_GT(solver.polyhedron_pair_work().touching, 0);
    EXPECT_GT(solver.polyhedron_wall_work().touching, 0);
    EXPECT_GT(w.discharged_count, 0);
    EXPECT_GT(w.removed_count, 0);
    std::cout << threads << " thread(s): " << steps << " steps, " << w.discharged_count << " discharged, "
              << w.removed_count << " removed, " << solver.polyhedron_pair_work().touching
              << " touching pair evaluations\n";
    return solver.state_hash();
  };
  EXPECT_EQ(run(1), run(2));
}

// Volume of a VTK polyhedron cell from its faces (divergence theorem over fan triangles): positive when
// every face is wound counter-clockwise seen from outside, as ParaView needs.
double cell_volume(vtkCell* cell) {
  double volume = 0.0;
  for (int f = 0; f < cell->GetNumberOfFaces(); ++f) {
    vtkCell* face = cell->GetFace(f);
    vtkPoints* p = face->GetPoints();
    double a[3], b[3], c[3];
    p->GetPoint(0, a);
    for (vtkIdType k = 1; k + 1 < face->GetNumberOfPoints(); ++k) {
      p->GetPoint(k, b);
      p->GetPoint(k + 1, c);
      volume += (Vec3(a[0], a[1], a[2]).dot(Vec3(b[0], b[1], b[2]).cross(Vec3(c[0], c[1], c[2])))) / 6.0;
    }
  }
  return volume;
}

// After 20 ms the cubes are falling and turning: each is one VTK_POLYHEDRON cell whose volume is the
// body's (1e-9 relative: the vertices are written as Float64, so only the summation's round-off is left)
// and whose cell arrays carry the body's id and vertical velocity (bit for bit, Float64).
TEST(PolyhedronHopper, FrameHasOnePolyhedronCellPerBody) {
  Solver solver(test::design1(cube_hopper(0.1)), 1);
  const long long steps = std::llround(0.02 / solver.scene().time_step);
  for (long long k = 0; k < steps; ++k) solver.step();
  const fs::path p =
      fs::temp_directory_path() / ("polydem_cube_frame_" + std::to_string(::getpid()) + ".vtu");
  write_particles_vtu(p, solver);
  vtkNew<vtkXMLUnstructuredGridReader> reader;
  reader->SetFileName(p.string().c_str());
  reader->Update();
  vtkUnstructuredGrid* grid = reader->GetOutput();
  const World& w = solver.world();
  const double volume = solver.scene().templates[0].polyhedron->volume();
  ASSERT_EQ(grid->GetNumberOfCells(), static_cast<vtkIdType>(w.body_count()));
  vtkDataArray* id = grid->GetCellData()->GetArray(std::string(contract::kId).c_str());
  vtkDataArray* vz = grid->GetCellData()->GetArray(std::string(contract::kVerticalVelocity).c_str());
  ASSERT_TRUE(id && vz);
  double worst = 0.0, fastest = 0.0;
  for (vtkIdType c = 0; c < grid->GetNumberOfCells(); ++c) {
    ASSERT_EQ(grid->GetCellType(c), VTK_POLYHEDRON);
    const std::size_t i = static_cast<std::size_t>(c);  // cells are written in body (id) order
    EXPECT_EQ(static_cast<long long>(id->GetTuple1(c)), static_cast<long long>(w.id[i]));
    const double v = cell_volume(grid->GetCell(c));
    worst = std::max(worst, std::abs(v - volume) / volume);
    EXPECT_NEAR(v, volume, 1e-9 * volume) << "cell " << c;
    EXPECT_EQ(vz->GetTuple1(c), w.velocity[i].z()) << "cell " << c;
    fastest = std::max(fastest, std::abs(w.velocity[i].z()));
  }
  std::cout << "frame: " << grid->GetNumberOfCells() << " polyhedron cells, worst relative volume error "
            << worst << ", largest |v_z| " << fastest << " m/s\n";
  EXPECT_GT(fastest, 0.1);  // the bodies are falling: the velocity check means something
  fs::remove(p);
}

}  // namespace
}  // namespace polydem
