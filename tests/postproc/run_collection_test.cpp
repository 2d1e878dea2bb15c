#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <utility>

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
  run.frame_count = 7;  // to 0.3 s; the gate is open at 0.2 s
  write_linear_discharge_run(dir.path(), run);
  SyntheticRunSettings changed = run.settings;
  changed.initial_mass = 9.0;
  write_particle_frame(dir.path() / "particles_000006.vtu", run.frames()[6], changed);
  EXPECT_NE(series_error(dir.path())
                .find("'initial_mass' is 9 but 10 in the frame before; it is a run "
                      "constant once the gate is open"),
            std::string::npos)
      << series_error(dir.path());
  // Grown after the gate opened: no pour can have added it.
  changed.initial_mass = 11.0;
  write_particle_frame(dir.path() / "particles_000006.vtu", run.frames()[6], changed);
  EXPECT_NE(series_error(dir.path()).find("'initial_mass' is 11 but 10 in the frame before"),
            std::string::npos)
      << series_error(dir.path());
}

// A pour (fill.pour) adds bodies, and initial mass, after t = 0 and before the gate opens: the series
// accepts a field that grows then, and takes the whole fill, the last frame's, as the initial mass. Falling,
// it is refused.
TEST(HopperSeries, APourGrowsTheInitialMassBeforeTheGateOpens) {
  ScratchDir dir;
  LinearDischarge run;
  run.frame_count = 5;  // 0, 0.05, 0.1, 0.15, 0.2 s; the gate is open at 0.2 s
  write_linear_discharge_run(dir.path(), run);
  SyntheticRunSettings before_pour = run.settings;
  before_pour.initial_mass = 8.0;
  write_particle_frame(dir.path() / "particles_000000.vtu", run.frames()[0], before_pour);
  EXPECT_EQ(series_error(dir.path()), "");
  EXPECT_EQ(read_hopper_series(dir.path()).initial_mass, 10.0);
  SyntheticRunSettings fallen = run.settings;
  fallen.initial_mass = 9.0;  // after 10 at 0.05 s
  write_particle_frame(dir.path() / "particles_000002.vtu", run.frames()[2], fallen);
  EXPECT_NE(series_error(dir.path()).find("'initial_mass' is 9 but 10 in the frame before; it only grows"),
            std::string::npos)
      << series_error(dir.path());
}

// The growth happened between two frames, so the frame before decides whether a pour can explain it: the
// frame at the gate's full opening (0.2 s) may carry the last batch poured after the frame at 0.15 s.
TEST(HopperSeries, ThePourIsJudgedByTheFrameBeforeTheGrowth) {
  ScratchDir dir;
  LinearDischarge run;
  run.frame_count = 7;  // to 0.3 s; the gate is open at 0.2 s
  write_linear_discharge_run(dir.path(), run);
  SyntheticRunSettings before_pour = run.settings;
  before_pour.initial_mass = 8.0;
  for (int k = 0; k < 4; ++k)  // 0 ... 0.15 s
    write_particle_frame(dir.path() / ("particles_00000" + std::to_string(k) + ".vtu"), run.frames()[k],
                         before_pour);
  EXPECT_EQ(series_error(dir.path()), "");
  EXPECT_EQ(read_hopper_series(dir.path()).initial_mass, 10.0);
  // Between 0.2 and 0.25 s the gate is open: growth there is refused.
  write_particle_frame(dir.path() / "particles_000004.vtu", run.frames()[4], before_pour);
  EXPECT_NE(series_error(dir.path())
                .find("'initial_mass' is 10 but 8 in the frame before; it is a run "
                      "constant once the gate is open"),
            std::string::npos)
      << series_error(dir.path());
}

// A run directory as polydem-solve leaves it, with run.json's fields edited by the test.
class UnfinishedRunTest : public ::testing::Test {
 protected:
  void SetUp() override {
    touch(dir_.path(), {"particles_000000.vtu", "walls_000000.vtu"});
    write_text(dir_.path() / "run.pvd",
               collection_with("<DataSet timestep=\"0\" part=\"0\" file=\"particles_000000.vtu\"/>\n"));
  }
  // run.json with `status` and the fields in `extra` merged in.
  void write_status(const std::string& status, const nlohmann::json& extra) {
    SyntheticRunJson run;
    run.status = status;
    run.simulated_time = 0.75;
    write_run_json(dir_.path(), run);
    nlohmann::json j = nlohmann::json::parse(read_text(dir_.path() / "run.json"));
    j.update(extra);
    write_text(dir_.path() / "run.json", j.dump(2));
  }
  std::string refusal() { return collection_error(dir_.path()); }
  std::filesystem::path run_json() const { return dir_.path() / "run.json"; }

  ScratchDir dir_;
};

std::string first_line(const std::filesystem::path& file) {
  std::ifstream in(file);
  std::string line;
  std::getline(in, line);
  return line;
}

std::string host_name() {
  char host[256] = {};
  gethostname(host, sizeof host - 1);
  return host;
}

// Field 22 of /proc/PID/stat, the test's own reading of it.
std::string start_ticks(pid_t pid) {
  const std::string stat = first_line("/proc/" + std::to_string(pid) + "/stat");
  std::istringstream fields(stat.substr(stat.rfind(')') + 2));
  std::string field;
  for (int k = 3; k <= 22; ++k) fields >> field;
  return field;
}

nlohmann::json process(long long pid, const std::string& host, const std::string& ticks) {
  return {{"process",
           {{"pid", pid},
            {"host", host},
            {"boot_id", first_line("/proc/sys/kernel/random/boot_id")},
            {"start_ticks", ticks}}},
          {"updated_at_utc", "2026-12-16T22:00:00Z"}};
}

TEST_F(UnfinishedRunTest, AFinishedRunIsRead) {
  write_status("finished", nlohmann::json::object());
  const RunCollection collection = read_run_collection(dir_.path());
  EXPECT_EQ(collection.status, "finished");
  EXPECT_EQ(collection.unfinished, "");
  EXPECT_EQ(unfinished_run_message(dir_.path()), "");
}

// The test process itself stands for a live run: its pid with its own start time.
TEST_F(UnfinishedRunTest, ARunningRunWhoseProcessLivesIsRefusedSayingSo) {
  write_status("running", process(getpid(), host_name(), start_ticks(getpid())));
  EXPECT_EQ(refusal(), run_json().string() + ": the run has not finished: status 'running' (process " +
                           std::to_string(getpid()) + " on " + host_name() +
                           " is still running, last updated 2026-12-16T22:00:00Z) at t = 0.75 s of 2 s; its "
                           "frames end where it stopped (pass --allow-unfinished to read them anyway)");
}

// A killed run: its pid is gone, or reused by a process that started at another time.
TEST_F(UnfinishedRunTest, ARunningRunWhoseProcessIsGoneIsRefusedAsKilled) {
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) _exit(0);
  ASSERT_EQ(waitpid(child, nullptr, 0), child);
  for (const auto& [pid, ticks] : {std::pair<long long, std::string>{child, "12345"},
                                   std::pair<long long, std::string>{getpid(), "1"}}) {
    write_status("running", process(pid, host_name(), ticks));
    EXPECT_NE(
        refusal().find("(process " + std::to_string(pid) + " on " + host_name() +
                       " is gone: the run was killed, last updated 2026-12-16T22:00:00Z) at t = 0.75 s"),
        std::string::npos)
        << refusal();
  }
}

// A killed run whose process is a zombie (dead, not yet reaped: a container without an init never reaps
// an orphan) is killed, not running, although /proc still lists its pid and start time.
TEST_F(UnfinishedRunTest, ARunningRunWhoseProcessIsAZombieIsRefusedAsKilled) {
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) _exit(0);
  std::string ticks;
  for (int k = 0; k < 200; ++k) {  // until the child has exited: its state is Z, its start time stays
    const std::string stat = first_line("/proc/" + std::to_string(child) + "/stat");
    if (stat.size() > stat.rfind(')') + 2 && stat[stat.rfind(')') + 2] == 'Z') {
      ticks = start_ticks(child);
      break;
    }
    usleep(10000);
  }
  ASSERT_FALSE(ticks.empty()) << "the child did not become a zombie";
  write_status("running", process(child, host_name(), ticks));
  const std::string message = refusal();
  ASSERT_EQ(waitpid(child, nullptr, 0), child);
  EXPECT_NE(message.find("(process " + std::to_string(child) + " on " + host_name() +
                         " is gone: the run was killed"),
            std::string::npos)
      << message;
}

TEST_F(UnfinishedRunTest, ARunningRunOfAnotherMachineOrWithoutAProcessRecordIsRefused) {
  write_status("running", process(getpid(), "elsewhere", start_ticks(getpid())));
  EXPECT_NE(refusal().find("status 'running' (process " + std::to_string(getpid()) +
                           " on elsewhere, last updated 2026-12-16T22:00:00Z, another machine or an earlier "
                           "boot: cannot tell from here whether it still runs)"),
            std::string::npos)
      << refusal();
  write_status("running", nlohmann::json::object());
  EXPECT_NE(refusal().find("status 'running' (killed or still running: run.json names no process)"),
            std::string::npos)
      << refusal();
}

TEST_F(UnfinishedRunTest, InterruptedAndFailedRunsAreRefusedWithTheirReason) {
  write_status("interrupted", {{"interrupted", {{"signal", "SIGTERM"}, {"signal_number", 15}}}});
  EXPECT_NE(
      refusal().find("the run has not finished: status 'interrupted' (stopped by SIGTERM) at t = 0.75 s"),
      std::string::npos)
      << refusal();
  write_status("failed", {{"error", "mass.csv: cannot write: File too large"}});
  EXPECT_NE(refusal().find("status 'failed' (mass.csv: cannot write: File too large) at t = 0.75"),
            std::string::npos)
      << refusal();
}

// Allowed, the collection is read and carries the text a caller warns with.
TEST_F(UnfinishedRunTest, AllowedItIsReadAndSaysWhy) {
  write_status("interrupted", {{"interrupted", {{"signal", "SIGINT"}, {"signal_number", 2}}}});
  const RunCollection collection = read_run_collection(dir_.path(), UnfinishedRun::kAllow);
  EXPECT_EQ(collection.particle_frames.size(), 1u);
  EXPECT_EQ(collection.status, "interrupted");
  EXPECT_EQ(collection.unfinished,
            dir_.path().string() +
                ": the run has not finished: status 'interrupted' (stopped by SIGINT) at "
                "t = 0.75 s of 2 s");
  EXPECT_EQ(unfinished_run_message(dir_.path()), collection.unfinished);
}

// A run.json that cannot say whether the run finished is an error naming it.
TEST_F(UnfinishedRunTest, ACorruptRunJsonIsAnError) {
  write_text(run_json(), "{\"status\": ");
  EXPECT_NE(collection_error(dir_.path()).find(run_json().string() + ": not valid JSON"), std::string::npos)
      << collection_error(dir_.path());
  write_text(run_json(), "{\"status\": 3}");
  EXPECT_EQ(collection_error(dir_.path()), run_json().string() + ": has no \"status\" string");
}

}  // namespace
}  // namespace polydem
