// Frames written by the solver read back with VTK's own reader give the same arrays, bit for bit.
#include <gtest/gtest.h>

#include <vtkCellData.h>
#include <vtkDataArray.h>
#include <vtkFieldData.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLUnstructuredGridReader.h>

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <sstream>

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

// Polyhedron cells carry the body's values as cell data, so filters on cells (Threshold on `template`,
// colouring a solid by its force) need no point-to-cell step; they equal the world's arrays.
TEST(Output, PolyhedronCellsCarryMassTemplateForceAndOrientation) {
  Solver solver(test::design1({"fill.mass=0.05", "particles.shape=ps3"}), 1);
  for (int k = 0; k < 300; ++k) solver.step();
  const fs::path dir = temp_dir("polyhedron_cells");
  write_particles_vtu(dir / "p.vtu", solver);
  auto grid = read(dir / "p.vtu");
  const World& w = solver.world();
  ASSERT_GT(w.body_count(), 1u);
  ASSERT_EQ(grid->GetNumberOfCells(), static_cast<vtkIdType>(w.body_count()));
  vtkCellData* cd = grid->GetCellData();
  vtkDataArray* mass = cd->GetArray(std::string(contract::kMass).c_str());
  vtkDataArray* templ = cd->GetArray(std::string(contract::kTemplate).c_str());
  vtkDataArray* force = cd->GetArray(std::string(contract::kForce).c_str());
  vtkDataArray* orientation = cd->GetArray(std::string(contract::kOrientation).c_str());
  ASSERT_TRUE(mass && templ && force && orientation);
  ASSERT_EQ(orientation->GetNumberOfComponents(), 4);
  ASSERT_EQ(force->GetNumberOfComponents(), 3);
  for (std::size_t i = 0; i < w.body_count(); ++i) {
    const auto c = static_cast<vtkIdType>(i);
    EXPECT_EQ(mass->GetTuple1(c), w.mass[i]);
    EXPECT_EQ(templ->GetTuple1(c), w.template_index[i]);
    for (int d = 0; d < 3; ++d) EXPECT_EQ(force->GetComponent(c, d), w.contact_force[i][d]);
    const Quat& q = w.orientation[i];
    EXPECT_EQ(orientation->GetComponent(c, 0), q.w());
    EXPECT_EQ(orientation->GetComponent(c, 1), q.x());
    EXPECT_EQ(orientation->GetComponent(c, 2), q.y());
    EXPECT_EQ(orientation->GetComponent(c, 3), q.z());
  }
  fs::remove_all(dir);
}

// run.pvd keeps its two parts (postproc reads it); particles.pvd and walls.pvd hold one part each, so
// a ParaView filter on one of them sees only bodies or only walls.
TEST(Output, OnePartCollectionsBesideRunPvd) {
  Solver solver(test::design1({"fill.mass=0.05"}), 1);
  const fs::path dir = temp_dir("collections");
  FrameWriter frames(dir);
  frames.write(solver);
  solver.step();
  frames.write(solver);
  auto read_file = [](const fs::path& p) {
    std::ifstream in(p);
    std::stringstream text;
    text << in.rdbuf();
    return text.str();
  };
  const std::string both = read_file(dir / "run.pvd");
  const std::string particles = read_file(dir / "particles.pvd");
  const std::string walls = read_file(dir / "walls.pvd");
  for (const char* f :
       {"particles_000000.vtu", "particles_000001.vtu", "walls_000000.vtu", "walls_000001.vtu"}) {
    EXPECT_NE(both.find(f), std::string::npos) << f;
    EXPECT_EQ(particles.find(f) != std::string::npos, std::string(f).rfind("particles", 0) == 0) << f;
    EXPECT_EQ(walls.find(f) != std::string::npos, std::string(f).rfind("walls", 0) == 0) << f;
  }
  EXPECT_NE(both.find("part=\"1\" file=\"walls_000001.vtu\""), std::string::npos) << both;
  EXPECT_NE(walls.find("part=\"0\" file=\"walls_000001.vtu\""), std::string::npos) << walls;
  for (const auto& entry : fs::directory_iterator(dir)) EXPECT_NE(entry.path().extension(), ".tmp");
  fs::remove_all(dir);
}

// /dev/full fails every write with ENOSPC: a temporary that is a link to it is a full disk for the one
// file. The error names the file and the reason; the earlier file stays, the temporary goes.
TEST(Output, FullDiskIsAnOutputErrorNamingTheFileAndLeavesTheEarlierOne) {
  const fs::path dir = temp_dir("full_disk");
  write_text_atomically(dir / "a.txt", "first");
  fs::create_symlink("/dev/full", dir / "a.txt.tmp");
  try {
    write_text_atomically(dir / "a.txt", std::string(1 << 16, 'x'));
    ADD_FAILURE() << "no error";
  } catch (const OutputError& e) {
    EXPECT_EQ(std::string(e.what()), (dir / "a.txt").string() + ": cannot write: No space left on device");
    EXPECT_EQ(e.error_number(), ENOSPC);
  }
  std::ifstream in(dir / "a.txt");
  std::string content;
  in >> content;
  EXPECT_EQ(content, "first");
  EXPECT_FALSE(fs::exists(fs::symlink_status(dir / "a.txt.tmp")));

  // A frame goes out through the same write.
  Solver solver(test::design1({"fill.mass=0.05"}), 1);
  fs::create_symlink("/dev/full", dir / "p.vtu.tmp");
  try {
    write_particles_vtu(dir / "p.vtu", solver);
    ADD_FAILURE() << "no error";
  } catch (const OutputError& e) {
    EXPECT_EQ(std::string(e.what()), (dir / "p.vtu").string() + ": cannot write: No space left on device");
  }
  EXPECT_FALSE(fs::exists(fs::symlink_status(dir / "p.vtu.tmp")));
  EXPECT_FALSE(fs::exists(dir / "p.vtu"));

  fs::remove_all(dir);
}

// VTK's own file output, under a file-size limit, reported success and left a truncated file: frames
// now go through the same checked write. In a child process, to keep the limit out of the test runner:
// SIGXFSZ ignored (as polydem-solve does), a limit below a frame's size, the message sent back through
// a pipe.
TEST(Output, FrameOverTheFileSizeLimitIsAnOutputErrorAndLeavesNoFile) {
  const fs::path dir = temp_dir("file_size_limit");
  Solver solver(test::design1({"fill.mass=0.05"}), 1);
  int channel[2];
  ASSERT_EQ(pipe(channel), 0);
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    close(channel[0]);
    std::signal(SIGXFSZ, SIG_IGN);
    const rlimit limit{512, 512};
    setrlimit(RLIMIT_FSIZE, &limit);
    std::string message = "no error";
    try {
      write_particles_vtu(dir / "p.vtu", solver);
    } catch (const OutputError& e) {
      message = e.what();
    } catch (const std::exception& e) {
      message = std::string("another exception: ") + e.what();
    }
    const ssize_t written = ::write(channel[1], message.data(), message.size());
    _exit(written == static_cast<ssize_t>(message.size()) ? 0 : 1);
  }
  close(channel[1]);
  std::string message;
  char buffer[512];
  for (ssize_t n; (n = ::read(channel[0], buffer, sizeof buffer)) > 0;) message.append(buffer, n);
  close(channel[0]);
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  EXPECT_EQ(message.rfind((dir / "p.vtu").string() + ": cannot write: File too large", 0), 0u) << message;
  EXPECT_FALSE(fs::exists(dir / "p.vtu.tmp"));
  EXPECT_FALSE(fs::exists(dir / "p.vtu"));
  fs::remove_all(dir);
}

TEST(Output, MissingDirectoryIsAnOutputErrorNamingTheFile) {
  const fs::path file = fs::temp_directory_path() / "polydem_no_such_directory" / "run.json";
  try {
    write_text_atomically(file, "{}");
    ADD_FAILURE() << "no error";
  } catch (const OutputError& e) {
    EXPECT_EQ(std::string(e.what()),
              file.string() + ": cannot create run.json.tmp: No such file or directory");
  }
}

}  // namespace
}  // namespace polydem
