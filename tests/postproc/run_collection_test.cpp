#include <gtest/gtest.h>

#include <filesystem>
#include <initializer_list>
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

// Empty files under the names a collection lists: read_run_collection checks that they exist, not
// what they hold.
void touch(const std::filesystem::path& dir, std::initializer_list<const char*> names) {
  for (const char* name : names) write_text(dir / name, "");
}

std::string collection_with(const std::string& data_sets) {
  return "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\"><Collection>\n" + data_sets +
         "</Collection></VTKFile>\n";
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
  touch(dir.path(), {"particles_000000.vtu", "particles_000001.vtu", "walls_000000.vtu", "walls_000001.vtu"});
  std::filesystem::create_directory(dir.path() / "frames");
  touch(dir.path(), {"frames/particles_000002.vtu"});
  write_text(dir.path() / "run.pvd",
             collection_with("<DataSet timestep=\"0.5\" part=\"0\" file=\"particles_000001.vtu\"/>\n"
                             "<DataSet timestep=\"0.5\" part=\"1\" file=\"walls_000001.vtu\"/>\n"
                             "<DataSet timestep=\"1\" part=\"0\" file=\"frames/particles_000002.vtu\"/>\n"
                             "<DataSet timestep=\"0\" part=\"0\" file=\"./particles_000000.vtu\"/>\n"
                             "<DataSet timestep=\"0\" part=\"1\" file=\"walls_000000.vtu\"/>\n"));
  const RunCollection collection = read_run_collection(dir.path());
  ASSERT_EQ(collection.particle_frames.size(), 3u);
  EXPECT_EQ(collection.particle_frames[0].time, 0.0);
  EXPECT_EQ(collection.particle_frames[0].file, dir.path() / "particles_000000.vtu");
  EXPECT_EQ(collection.particle_frames[1].time, 0.5);
  EXPECT_EQ(collection.particle_frames[1].file, dir.path() / "particles_000001.vtu");
  EXPECT_EQ(collection.particle_frames[2].file, dir.path() / "frames" / "particles_000002.vtu");
}

// A run lists only its own frames: a path out of the run directory is how another run's frames get in.
TEST(RunCollection, RefusesFramesOutsideTheRunDirectory) {
  ScratchDir dir;
  const std::filesystem::path run = dir.path() / "run";
  const std::filesystem::path other = dir.path() / "other";
  std::filesystem::create_directories(run);
  std::filesystem::create_directories(other);
  touch(run, {"particles_000000.vtu"});
  touch(other, {"particles_000001.vtu"});
  const std::string pvd = (run / "run.pvd").string();
  for (const std::string& outside :
       {std::string("../other/particles_000001.vtu"), (other / "particles_000001.vtu").string(),
        std::string("frames/../../other/particles_000001.vtu")}) {
    write_text(pvd, collection_with("<DataSet timestep=\"0\" part=\"0\" file=\"particles_000000.vtu\"/>\n"
                                    "<DataSet timestep=\"0.05\" part=\"0\" file=\"" +
                                    outside + "\"/>\n"));
    EXPECT_EQ(collection_error(run),
              pvd + ": DataSet 2 lists '" + outside +
                  "', which is not a file inside the run directory; a run lists only its "
                  "own frames, by names relative to its run.pvd");
  }
}

TEST(RunCollection, MissingListedFileNamesBoth) {
  ScratchDir dir;
  touch(dir.path(), {"particles_000000.vtu", "walls_000000.vtu"});
  const std::string pvd = (dir.path() / "run.pvd").string();
  write_text(pvd, collection_with("<DataSet timestep=\"0\" part=\"0\" file=\"particles_000000.vtu\"/>\n"
                                  "<DataSet timestep=\"0\" part=\"1\" file=\"walls_000000.vtu\"/>\n"
                                  "<DataSet timestep=\"0.05\" part=\"0\" file=\"particles_000001.vtu\"/>\n"));
  EXPECT_EQ(collection_error(dir.path()),
            pvd + ": DataSet 3 lists particles_000001.vtu, which does not exist (" +
                (dir.path() / "particles_000001.vtu").string() + ")");
  // A wall frame is a file of the run as much as a particle frame is.
  write_text(pvd, collection_with("<DataSet timestep=\"0\" part=\"0\" file=\"particles_000000.vtu\"/>\n"
                                  "<DataSet timestep=\"0\" part=\"1\" file=\"walls_000009.vtu\"/>\n"));
  EXPECT_NE(collection_error(dir.path()).find("DataSet 2 lists walls_000009.vtu, which does not exist"),
            std::string::npos);
}

TEST(RunCollection, FrameNumbersMustRiseWithTime) {
  ScratchDir dir;
  touch(dir.path(), {"particles_000000.vtu", "particles_000001.vtu", "particles_000007.vtu", "frame.vtu"});
  const std::string pvd = (dir.path() / "run.pvd").string();
  // Frame 7 at 0.05 s before frame 1 at 0.1 s: two runs' numbering interleaved.
  write_text(pvd, collection_with("<DataSet timestep=\"0\" part=\"0\" file=\"particles_000000.vtu\"/>\n"
                                  "<DataSet timestep=\"0.05\" part=\"0\" file=\"particles_000007.vtu\"/>\n"
                                  "<DataSet timestep=\"0.1\" part=\"0\" file=\"particles_000001.vtu\"/>\n"));
  EXPECT_EQ(collection_error(dir.path()),
            pvd +
                ": lists particles_000001.vtu at t = 0.1 s after particles_000007.vtu at t = 0.05 s; frame "
                "numbers must rise with time (frames of two runs mixed?)");
  write_text(pvd, collection_with("<DataSet timestep=\"0\" part=\"0\" file=\"frame.vtu\"/>\n"));
  EXPECT_EQ(
      collection_error(dir.path()),
      pvd + ": DataSet 1 lists frame.vtu as a particle frame; the solver names them particles_NNNNNN.vtu");
}

TEST(RunCollection, MissingRunPvdNamesIt) {
  ScratchDir dir;
  EXPECT_EQ(collection_error(dir.path()).rfind((dir.path() / "run.pvd").string() + ": missing", 0), 0u);
  EXPECT_EQ(collection_error(dir.path() / "nowhere"),
            (dir.path() / "nowhere").string() + ": is not a directory");
}

TEST(RunCollection, RejectsMalformedCollections) {
  ScratchDir dir;
  touch(dir.path(), {"particles_000000.vtu", "particles_000001.vtu", "walls_000000.vtu"});
  const std::string pvd = (dir.path() / "run.pvd").string();
  write_text(pvd, "<VTKFile type=\"Collection\"><Collection><DataSet timestep=\"0\"");
  EXPECT_EQ(collection_error(dir.path()).rfind(pvd + ": is not readable XML", 0), 0u)
      << collection_error(dir.path());

  write_text(pvd, "<VTKFile type=\"UnstructuredGrid\"></VTKFile>");
  EXPECT_NE(collection_error(dir.path()).find("is not a VTK collection"), std::string::npos);

  write_text(pvd,
             "<VTKFile type=\"Collection\"><Collection><DataSet timestep=\"0\" "
             "file=\"particles_000000.vtu\"/></Collection></VTKFile>");
  EXPECT_EQ(collection_error(dir.path()), pvd + ": DataSet 1 has no 'part' attribute");

  write_text(pvd,
             "<VTKFile type=\"Collection\"><Collection><DataSet timestep=\"zero\" part=\"0\" "
             "file=\"particles_000000.vtu\"/></Collection></VTKFile>");
  EXPECT_EQ(collection_error(dir.path()), pvd + ": DataSet 1: timestep 'zero' is not a finite number");
  // NaN would break the sort by time; infinity is no time of a run.
  for (const char* text : {"nan", "-inf", "1e999"}) {
    write_text(pvd, collection_with(std::string("<DataSet timestep=\"") + text +
                                    "\" part=\"0\" file=\"particles_000000.vtu\"/>\n"));
    EXPECT_EQ(collection_error(dir.path()),
              pvd + ": DataSet 1: timestep '" + text + "' is not a finite number");
  }

  write_text(pvd,
             "<VTKFile type=\"Collection\"><Collection><DataSet timestep=\"0\" part=\"1\" "
             "file=\"walls_000000.vtu\"/></Collection></VTKFile>");
  EXPECT_EQ(collection_error(dir.path()), pvd + ": lists no particle frames (DataSet part=\"0\")");

  write_text(pvd,
             "<VTKFile type=\"Collection\"><Collection><DataSet timestep=\"1\" part=\"0\" "
             "file=\"particles_000000.vtu\"/><DataSet timestep=\"1.0000000001\" part=\"0\" "
             "file=\"particles_000001.vtu\"/></Collection></VTKFile>");
  EXPECT_EQ(collection_error(dir.path()), pvd +
                                              ": lists two particle frames at t = 1.0000000001 s "
                                              "(particles_000000.vtu and particles_000001.vtu)");
}

TEST(HopperSeries, MissingFrameFileNamesIt) {
  ScratchDir dir;
  LinearDischarge run;
  run.frame_count = 5;
  write_linear_discharge_run(dir.path(), run);
  std::filesystem::remove(dir.path() / "particles_000003.vtu");
  EXPECT_EQ(series_error(dir.path())
                .rfind((dir.path() / "run.pvd").string() +
                           ": DataSet 7 lists particles_000003.vtu, which does not exist",
                       0),
            0u)
      << series_error(dir.path());
}

TEST(HopperSeries, FrameTimeMustMatchTheCollection) {
  ScratchDir dir;
  LinearDischarge run;
  run.frame_count = 3;
  write_linear_discharge_run(dir.path(), run);
  // Put the third frame in the second one's place: the collection says 0.05 s, the frame says 0.1 s.
  std::filesystem::copy_file(dir.path() / "particles_000002.vtu", dir.path() / "particles_000001.vtu",
                             std::filesystem::copy_options::overwrite_existing);
  EXPECT_EQ(series_error(dir.path()),
            (dir.path() / "particles_000001.vtu").string() +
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
