// Frames written by the solver read back with VTK's own reader give the same arrays, bit for bit.
#include <gtest/gtest.h>

#include <vtkDataArray.h>
#include <vtkFieldData.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLUnstructuredGridReader.h>

#include <filesystem>
#include <fstream>

#include "polydem/atomic_file.hpp"
#include "polydem/frame_writer.hpp"
#include "polydem/output_contract.hpp"
#include "test_scenes.hpp"

namespace polydem {
namespace {

namespace fs = std::filesystem;

fs::path temp_dir(const std::string& name) {
  fs::path p = fs::temp_directory_path() / ("polydem_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

vtkSmartPointer<vtkUnstructuredGrid> read(const fs::path& p) {
  vtkNew<vtkXMLUnstructuredGridReader> reader;
  reader->SetFileName(p.string().c_str());
  reader->Update();
  return reader->GetOutput();
}

TEST(Output, ParticleFrameRoundTrip) {
  Solver solver(test::design1({"fill.mass=1.0"}), 1);
  for (int k = 0; k < 2000; ++k) solver.step();  // bodies in motion, some contacts
  const fs::path dir = temp_dir("roundtrip");
  write_particles_vtu(dir / "p.vtu", solver);
  auto grid = read(dir / "p.vtu");
  const World& w = solver.world();
  ASSERT_EQ(grid->GetNumberOfPoints(), static_cast<vtkIdType>(w.body_count()));
  ASSERT_EQ(grid->GetNumberOfCells(), static_cast<vtkIdType>(w.body_count()));
  vtkPointData* pd = grid->GetPointData();
  auto array = [&](std::string_view name) {
    vtkDataArray* a = pd->GetArray(std::string(name).c_str());
    EXPECT_NE(a, nullptr) << name;
    return a;
  };
  vtkDataArray *id = array(contract::kId), *mass = array(contract::kMass), *radius = array(contract::kRadius),
               *vel = array(contract::kVelocity), *vz = array(contract::kVerticalVelocity),
               *omega = array(contract::kAngularVelocity), *force = array(contract::kForce),
               *center = array(contract::kCenter);
  ASSERT_TRUE(id && mass && radius && vel && vz && omega && force && center);
  for (std::size_t i = 0; i < w.body_count(); ++i) {
    const auto k = static_cast<vtkIdType>(i);
    double p[3];
    grid->GetPoint(k, p);
    EXPECT_EQ(Vec3(p[0], p[1], p[2]), w.position[i]);
    EXPECT_EQ(static_cast<BodyId>(id->GetTuple1(k)), w.id[i]);
    EXPECT_EQ(mass->GetTuple1(k), w.mass[i]);
    EXPECT_EQ(radius->GetTuple1(k), w.radius[i]);
    EXPECT_EQ(vz->GetTuple1(k), w.velocity[i].z());
    for (int c = 0; c < 3; ++c) {
      EXPECT_EQ(vel->GetComponent(k, c), w.velocity[i][c]);
      EXPECT_EQ(omega->GetComponent(k, c), w.angular_velocity[i][c]);
      EXPECT_EQ(force->GetComponent(k, c), w.contact_force[i][c]);
      EXPECT_EQ(center->GetComponent(k, c), w.position[i][c]);
    }
  }
  vtkFieldData* fd = grid->GetFieldData();
  ASSERT_NE(fd->GetArray(std::string(contract::kFieldTime).c_str()), nullptr);
  EXPECT_EQ(fd->GetArray(std::string(contract::kFieldTime).c_str())->GetTuple1(0), w.time);
  EXPECT_EQ(fd->GetArray(std::string(contract::kFieldInitialMass).c_str())->GetTuple1(0),
            ng_to_kg(w.initial_mass_ng));
  // Nothing temporary is left behind.
  for (const auto& e : fs::directory_iterator(dir)) EXPECT_NE(e.path().extension(), ".tmp") << e.path();
  fs::remove_all(dir);
}

TEST(Output, WallFrameHasGateAtItsPose) {
  Solver solver(test::design1({"fill.mass=0.1", "hopper.gate_open_start=0.0", "hopper.gate_open_end=0.01"}),
                1);
  for (int k = 0; k < 1500; ++k) solver.step();  // past the opening
  const fs::path dir = temp_dir("walls");
  write_walls_vtu(dir / "w.vtu", solver);
  auto grid = read(dir / "w.vtu");
  std::size_t triangles = 0;
  for (const Wall& w : solver.scene().walls) triangles += w.triangles.size();
  EXPECT_EQ(grid->GetNumberOfCells(), static_cast<vtkIdType>(triangles));
  // The gate is the last wall; its x range has moved by its full displacement.
  const Wall& gate = solver.scene().walls.back();
  double bounds[6];
  grid->GetCell(grid->GetNumberOfCells() - 1)->GetBounds(bounds);
  double min_x = 1e9;
  for (const Vec3& v : gate.vertices) min_x = std::min(min_x, v.x());
  EXPECT_NEAR(bounds[0], min_x + gate.motion.displacement.x(), 1e-12);
  fs::remove_all(dir);
}

TEST(Output, AtomicWriteLeavesNoPartialFile) {
  const fs::path dir = temp_dir("atomic");
  write_text_atomically(dir / "a.txt", "first");
  EXPECT_THROW(write_atomically(dir / "a.txt",
                                [](const fs::path& temp) {
                                  std::ofstream(temp) << "half";
                                  throw std::runtime_error("killed");
                                }),
               std::runtime_error);
  std::ifstream in(dir / "a.txt");
  std::string content;
  in >> content;
  EXPECT_EQ(content, "first");
  EXPECT_FALSE(fs::exists(dir / "a.txt.tmp"));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace polydem
