// A run stopped from outside, as it happens to a user: the real polydem-solve binary in a child process,
// sent SIGTERM, SIGINT or SIGKILL while it writes frames. What must hold afterwards is what a reader of
// the run directory relies on (solver/DESIGN.md, "Run lifecycle"): exit code, run.json's status, run.pvd
// listing the frames on disk, every VTU readable, mass.csv whole. Each run is a dozen spheres falling out of
// design 1 with frames every 40 steps, so a stop at a random moment is likely to land in a frame write.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>
#include <vtkNew.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLUnstructuredGridReader.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;

std::string read_text(const fs::path& file) {
  std::ifstream in(file);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// A run that would last about half a minute: the test stops it long before.
std::vector<std::string> long_run(const fs::path& out) {
  return {POLYDEM_SOLVE_BIN,
          std::string(POLYDEM_SOURCE_DIR) + "/hoppers/design1.cfg",
          "--set",
          "fill.mass=0.1",
          "--set",
          "stop.enabled=false",
          "--end-time",
          "60",
          "--frame-interval",
          "0.0005",
          "--threads",
          "1",
          "--out",
          out.string()};
}

class SolveSignal : public ::testing::Test {
 protected:
  void SetUp() override {
    scratch_ = fs::temp_directory_path() / ("polydem_solve_signal_" + std::to_string(::getpid()) + "_" +
                                            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(scratch_);
    fs::create_directories(scratch_);
  }
  void TearDown() override {
    if (child_ > 0) {
      ::kill(child_, SIGKILL);
      ::waitpid(child_, nullptr, 0);
    }
    fs::remove_all(scratch_);
  }

  fs::path run_dir() const { return scratch_ / "run"; }
  fs::path err_file() const { return scratch_ / "solve.err"; }

  void start(const std::vector<std::string>& arguments) {
    child_ = ::fork();
    ASSERT_GE(child_, 0);
    if (child_ == 0) {
      const std::string err = err_file().string();
      if (!std::freopen("/dev/null", "w", stdout) || !std::freopen(err.c_str(), "w", stderr)) _exit(127);
      std::vector<char*> argv;
      for (const std::string& a : arguments) argv.push_back(const_cast<char*>(a.c_str()));
      argv.push_back(nullptr);
      ::execv(argv[0], argv.data());
      _exit(127);
    }
  }

  // Waits until run.json reports at least `frames` frames (the run is well under way).
  void wait_for_frames(int frames) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    while (std::chrono::steady_clock::now() < deadline) {
      const std::string text = read_text(run_dir() / "run.json");
      if (!text.empty()) {
        const Json j = Json::parse(text);  // written atomically: never a partial file
        if (j.at("frames").get<int>() >= frames) return;
      }
      int status = 0;
      ASSERT_EQ(::waitpid(child_, &status, WNOHANG), 0)
          << "polydem-solve ended early: " << read_text(err_file());
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    FAIL() << "no frames within 60 s: " << read_text(err_file());
  }

  // The raw wait status of the child after sending it `signal`.
  int stop_with(int signal) {
    EXPECT_EQ(::kill(child_, signal), 0);
    int status = 0;
    EXPECT_EQ(::waitpid(child_, &status, 0), child_);
    child_ = -1;
    return status;
  }

  fs::path scratch_;
  pid_t child_ = -1;
};

std::set<std::string> frames_on_disk(const fs::path& dir) {
  std::set<std::string> names;
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (entry.path().extension() == ".vtu") names.insert(entry.path().filename().string());
  }
  return names;
}

std::vector<std::string> frames_listed(const fs::path& dir, const char* collection = "run.pvd") {
  const std::string pvd = read_text(dir / collection);
  std::vector<std::string> names;
  const std::regex file(R"(file="([^"]+)\")");
  for (auto it = std::sregex_iterator(pvd.begin(), pvd.end(), file); it != std::sregex_iterator(); ++it)
    names.push_back((*it)[1].str());
  return names;
}

std::vector<std::string> stray_temporaries(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (entry.path().extension() == ".tmp") names.push_back(entry.path().filename().string());
  }
  return names;
}

// VTK's reader reports a damaged file through its error output and returns an empty grid; a particle
// frame of this scene has one point per sphere, a wall frame the hopper's triangles.
bool readable(const fs::path& file) {
  vtkNew<vtkXMLUnstructuredGridReader> reader;
  reader->SetFileName(file.string().c_str());
  reader->Update();
  return reader->GetErrorCode() == 0 && reader->GetOutput()->GetNumberOfPoints() > 0;
}

// mass.csv is whole: the header, then rows of five fields, the last ending in a newline.
void expect_whole_mass_csv(const fs::path& file, double last_time) {
  const std::string text = read_text(file);
  ASSERT_FALSE(text.empty());
  EXPECT_EQ(text.back(), '\n');
  std::istringstream lines(text);
  std::string line;
  std::getline(lines, line);
  EXPECT_EQ(line.rfind("time", 0), 0u) << line;
  std::string last;
  int rows = 0;
  while (std::getline(lines, line)) {
    EXPECT_EQ(std::count(line.begin(), line.end(), ','), 4) << line;
    last = line;
    ++rows;
  }
  ASSERT_GE(rows, 1);
  if (last_time >= 0) EXPECT_DOUBLE_EQ(std::stod(last.substr(0, last.find(','))), last_time) << last;
}

void expect_interrupted(const fs::path& dir, int signal, const char* name) {
  const Json j = Json::parse(read_text(dir / "run.json"));
  EXPECT_EQ(j.at("status"), "interrupted");
  EXPECT_EQ(j.at("interrupted").at("signal"), name);
  EXPECT_EQ(j.at("interrupted").at("signal_number"), signal);
  EXPECT_EQ(j.at("stop").at("reason"), "interrupted");
  const double time = j.at("simulated_time_s").get<double>();
  const long long steps = j.at("steps").get<long long>();
  const double dt = j.at("time_step_s").get<double>();
  EXPECT_GT(steps, 0);
  EXPECT_LT(time, 60.0);
  EXPECT_NEAR(time, static_cast<double>(steps) * dt, 1e-9 * time);
  // The frames it owes: the last one is of the state it stopped in, and run.pvd lists exactly the files.
  const std::vector<std::string> listed = frames_listed(dir);
  const std::set<std::string> on_disk = frames_on_disk(dir);
  EXPECT_EQ(std::set<std::string>(listed.begin(), listed.end()), on_disk);
  std::vector<std::string> parts = frames_listed(dir, "particles.pvd");
  for (const std::string& f : frames_listed(dir, "walls.pvd")) parts.push_back(f);
  EXPECT_EQ(std::set<std::string>(parts.begin(), parts.end()), on_disk);
  EXPECT_EQ(static_cast<int>(listed.size()), 2 * j.at("frames").get<int>());
  const Json& timeline = j.at("frame_timeline").at("rows");
  ASSERT_FALSE(timeline.empty());
  EXPECT_EQ(timeline.back().at(0).get<double>(), time);
  for (const std::string& f : on_disk) EXPECT_TRUE(readable(dir / f)) << f;
  EXPECT_TRUE(stray_temporaries(dir).empty());
  expect_whole_mass_csv(dir / "mass.csv", -1.0);
  // The mass record ends at the step reached: its last time is the run's time as mass.csv prints it.
  const std::string mass = read_text(dir / "mass.csv");
  const std::string last_row = mass.substr(mass.rfind('\n', mass.size() - 2) + 1);
  EXPECT_NEAR(std::stod(last_row), time, 1e-11);
}

TEST_F(SolveSignal, SigtermStopsAtAStepWritesWhatItOwesAndExits143) {
  start(long_run(run_dir()));
  wait_for_frames(5);
  const int status = stop_with(SIGTERM);
  ASSERT_TRUE(WIFEXITED(status)) << "killed by signal " << WTERMSIG(status);
  EXPECT_EQ(WEXITSTATUS(status), 143) << read_text(err_file());
  expect_interrupted(run_dir(), SIGTERM, "SIGTERM");
  EXPECT_NE(read_text(err_file()).find("interrupted by signal 15"), std::string::npos)
      << read_text(err_file());
}

TEST_F(SolveSignal, SigintStopsAtAStepWritesWhatItOwesAndExits130) {
  start(long_run(run_dir()));
  wait_for_frames(5);
  const int status = stop_with(SIGINT);
  ASSERT_TRUE(WIFEXITED(status)) << "killed by signal " << WTERMSIG(status);
  EXPECT_EQ(WEXITSTATUS(status), 130) << read_text(err_file());
  expect_interrupted(run_dir(), SIGINT, "SIGINT");
}

// What a SIGKILL must leave, whenever it comes: run.json whole and "running", every frame a collection
// lists on disk, every VTU readable, mass.csv whole; a frame on disk but not in run.pvd can only be the
// one being committed (its VTUs are renamed into place just before run.pvd). Before the first frame is
// committed there is no run.pvd, before the first frame's mass row no mass.csv, before the first run.json
// nothing.
void expect_consistent_after_kill(const fs::path& dir) {
  if (!fs::exists(dir / "run.json")) {  // killed before the first run.json was in place
    EXPECT_TRUE(frames_on_disk(dir).empty());
    EXPECT_FALSE(fs::exists(dir / "run.pvd"));
    return;
  }
  const Json j = Json::parse(read_text(dir / "run.json"));
  EXPECT_EQ(j.at("status"), "running");
  const std::vector<std::string> listed =
      fs::exists(dir / "run.pvd") ? frames_listed(dir) : std::vector<std::string>{};
  const std::set<std::string> on_disk = frames_on_disk(dir);
  for (const std::string& f : listed) EXPECT_EQ(on_disk.count(f), 1u) << f << " listed but missing";
  for (const char* collection : {"particles.pvd", "walls.pvd"}) {
    if (!fs::exists(dir / collection)) continue;
    for (const std::string& f : frames_listed(dir, collection))
      EXPECT_EQ(on_disk.count(f), 1u) << f << " listed in " << collection << " but missing";
  }
  const int frames = static_cast<int>(listed.size()) / 2;
  char next[2][32];
  std::snprintf(next[0], sizeof next[0], "particles_%06d.vtu", frames);
  std::snprintf(next[1], sizeof next[1], "walls_%06d.vtu", frames);
  for (const std::string& f : on_disk) {
    EXPECT_TRUE(readable(dir / f)) << f;
    if (std::find(listed.begin(), listed.end(), f) == listed.end())
      EXPECT_TRUE(f == next[0] || f == next[1]) << f << " on disk, not listed";
  }
  if (fs::exists(dir / "mass.csv"))
    expect_whole_mass_csv(dir / "mass.csv", -1.0);
  else
    EXPECT_LE(listed.size(), 2u) << "frames listed but no mass.csv";
}

std::string boot_id() {
  std::ifstream in("/proc/sys/kernel/random/boot_id");
  std::string id;
  std::getline(in, id);
  return id;
}

// SIGKILL cannot be handled: what stays must be consistent by construction. Kills at several delays
// after a frame count is reached land at different points of the frame-write cycle.
TEST_F(SolveSignal, SigkillLeavesReadableFramesAListThatMatchesAndARunThatSaysItDidNotFinish) {
  for (const int delay_ms : {0, 3, 11, 29}) {
    SCOPED_TRACE("kill " + std::to_string(delay_ms) + " ms after the third frame");
    fs::remove_all(run_dir());
    start(long_run(run_dir()));
    wait_for_frames(3);
    const pid_t pid = child_;
    std::this_thread::sleep_for(std::chrono::milliseconds(delay_ms));
    const int status = stop_with(SIGKILL);
    ASSERT_TRUE(WIFSIGNALED(status));
    const Json j = Json::parse(read_text(run_dir() / "run.json"));
    EXPECT_EQ(j.at("process").at("pid").get<long long>(), pid);
    EXPECT_EQ(j.at("process").at("boot_id"), boot_id());
    EXPECT_FALSE(j.at("process").at("start_ticks").get<std::string>().empty());
    EXPECT_FALSE(j.at("updated_at_utc").get<std::string>().empty());
    expect_consistent_after_kill(run_dir());
  }
}

// A timed kill rarely lands between two renames; strace's fault injection kills at the k-th rename
// exactly. A frame is seven renames (two VTUs, three collections, mass.csv, run.json), so k over two
// cycles kills at every point between the files of a frame, and before each file is in place.
TEST_F(SolveSignal, SigkillAtEachRenameOfAFrameLeavesAConsistentRun) {
  if (std::system("command -v strace >/dev/null 2>&1") != 0)
    GTEST_SKIP() << "strace is not installed (Debian: apt-get install strace)";
  for (int k = 2; k <= 16; ++k) {
    SCOPED_TRACE("kill at rename " + std::to_string(k));
    fs::remove_all(run_dir());
    std::vector<std::string> arguments = {
        "/usr/bin/env", "strace",
        "-f",           "-qq",
        "-o",           "/dev/null",
        "-e",           "trace=rename",
        "-e",           "inject=rename:signal=SIGKILL:when=" + std::to_string(k)};
    for (const std::string& a : long_run(run_dir())) arguments.push_back(a);
    start(arguments);
    int status = 0;
    ASSERT_EQ(::waitpid(child_, &status, 0), child_);
    child_ = -1;
    ASSERT_FALSE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "the run was not killed";
    expect_consistent_after_kill(run_dir());
  }
}

}  // namespace
