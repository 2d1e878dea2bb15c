#include <gtest/gtest.h>

#include <string>

#include "polydem_post/errors.hpp"
#include "polydem_post/hopper_mass.hpp"
#include "polydem_post/run_collection.hpp"
#include "synthetic_run.hpp"

namespace polydem {
namespace {

std::string collection_error(const std::filesystem::path& run_dir) {
  try {
    read_run_collection(run_dir);
  } catch (const InputError& error) {
    return error.what();
  }
  return "";
}

std::string series_error(const std::filesystem::path& run_dir) {
  try {
    read_hopper_series(run_dir);
  } catch (const InputError& error) {
    return error.what();
  }
  return "";
}

TEST(RunCollection, ListsParticleFramesInTimeOrder) {
  ScratchDir dir;
  write_text(dir.path() / "run.pvd",
             "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\"><Collection>\n"
             "<DataSet timestep=\"0.5\" part=\"0\" file=\"particles_000001.vtu\"/>\n"
             "<DataSet timestep=\"0.5\" part=\"1\" file=\"walls_000001.vtu\"/>\n"
             "<DataSet timestep=\"0\" part=\"0\" file=\"/elsewhere/particles_000000.vtu\"/>\n"
             "<DataSet timestep=\"0\" part=\"1\" file=\"walls_000000.vtu\"/>\n"
             "</Collection></VTKFile>\n");
  const RunCollection collection = read_run_collection(dir.path());
  ASSERT_EQ(collection.particle_frames.size(), 2u);
  EXPECT_EQ(collection.particle_frames[0].time, 0.0);
  EXPECT_EQ(collection.particle_frames[0].file, "/elsewhere/particles_000000.vtu");
  EXPECT_EQ(collection.particle_frames[1].time, 0.5);
  EXPECT_EQ(collection.particle_frames[1].file, dir.path() / "particles_000001.vtu");
}

TEST(RunCollection, MissingRunPvdNamesIt) {
  ScratchDir dir;
  EXPECT_EQ(collection_error(dir.path()).rfind((dir.path() / "run.pvd").string() + ": missing", 0), 0u);
  EXPECT_EQ(collection_error(dir.path() / "nowhere"),
            (dir.path() / "nowhere").string() + ": is not a directory");
}

TEST(RunCollection, RejectsMalformedCollections) {
  ScratchDir dir;
  const std::string pvd = (dir.path() / "run.pvd").string();
  write_text(pvd, "<VTKFile type=\"Collection\"><Collection><DataSet timestep=\"0\"");
  EXPECT_EQ(collection_error(dir.path()).rfind(pvd + ": is not readable XML", 0), 0u)
      << collection_error(dir.path());

  write_text(pvd, "<VTKFile type=\"UnstructuredGrid\"></VTKFile>");
  EXPECT_NE(collection_error(dir.path()).find("is not a VTK collection"), std::string::npos);

  write_text(pvd,
             "<VTKFile type=\"Collection\"><Collection><DataSet timestep=\"0\" "
             "file=\"a.vtu\"/></Collection></VTKFile>");
  EXPECT_EQ(collection_error(dir.path()), pvd + ": DataSet 1 has no 'part' attribute");

  write_text(pvd,
             "<VTKFile type=\"Collection\"><Collection><DataSet timestep=\"zero\" part=\"0\" "
             "file=\"a.vtu\"/></Collection></VTKFile>");
  EXPECT_EQ(collection_error(dir.path()), pvd + ": DataSet 1: timestep 'zero' is not a number");

  write_text(pvd,
             "<VTKFile type=\"Collection\"><Collection><DataSet timestep=\"0\" part=\"1\" "
             "file=\"w.vtu\"/></Collection></VTKFile>");
  EXPECT_EQ(collection_error(dir.path()), pvd + ": lists no particle frames (DataSet part=\"0\")");

  write_text(pvd,
             "<VTKFile type=\"Collection\"><Collection><DataSet timestep=\"1\" part=\"0\" file=\"a.vtu\"/>"
             "<DataSet timestep=\"1.0000000001\" part=\"0\" file=\"b.vtu\"/></Collection></VTKFile>");
  EXPECT_EQ(collection_error(dir.path()),
            pvd + ": lists two particle frames at t = 1.0000000001 s (a.vtu and b.vtu)");
}

TEST(HopperSeries, MissingFrameFileNamesIt) {
  ScratchDir dir;
  LinearDischarge run;
  run.frame_count = 5;
  write_linear_discharge_run(dir.path(), run);
  std::filesystem::remove(dir.path() / "particles_000003.vtu");
  EXPECT_EQ(series_error(dir.path()).rfind((dir.path() / "particles_000003.vtu").string() + ": missing", 0),
            0u)
      << series_error(dir.path());
}

TEST(HopperSeries, FrameTimeMustMatchTheCollection) {
  ScratchDir dir;
  LinearDischarge run;
  run.frame_count = 3;
  write_linear_discharge_run(dir.path(), run);
  // Point the second entry at the third frame: the collection says 0.05 s, the frame says 0.1 s.
  std::string pvd = read_text(dir.path() / "run.pvd");
  pvd.replace(pvd.find("particles_000001.vtu"), 20, "particles_000002.vtu");
  write_text(dir.path() / "run.pvd", pvd);
  EXPECT_EQ(series_error(dir.path()),
            (dir.path() / "particles_000002.vtu").string() +
                ": field data time 0.1 s disagrees with its run.pvd timestep 0.05 s");
}

TEST(HopperSeries, RunConstantsMustNotChange) {
  ScratchDir dir;
  LinearDischarge run;
  run.frame_count = 3;
  write_linear_discharge_run(dir.path(), run);
  SyntheticRunSettings changed = run.settings;
  changed.initial_mass = 9.0;
  write_particle_frame(dir.path() / "particles_000002.vtu", run.frames()[2], changed);
  EXPECT_NE(series_error(dir.path()).find("'initial_mass' is 9 but 10 in the first frame"), std::string::npos)
      << series_error(dir.path());
}

}  // namespace
}  // namespace polydem
