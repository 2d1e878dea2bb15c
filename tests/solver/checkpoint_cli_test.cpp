// polydem-solve --resume on the real binary: a run stopped by SIGTERM, or killed by SIGKILL at an arbitrary
// moment (timed, and at exact renames of its files with strace's fault injection, which covers a kill in
// a frame write and in a checkpoint write), then resumed at another thread count, must end as the run that
// never stopped: the same state hash in run.json, and run.pvd, particles.pvd, walls.pvd and mass.csv
// byte for byte the same (no gap, no duplicate row), and the same last frame. A checkpoint of another
// scene or binary, a damaged one, a finished run and a live one are refused with exit 2.
#include <gtest/gtest.h>

#include <cstring>
#include <iostream>
#include <nlohmann/json.hpp>
#include <set>

#include "polydem/checkpoint.hpp"
#include "solve_process.hpp"
#include "test_scenes.hpp"

namespace polydem::test {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;

std::vector<std::string> run_arguments(const fs::path& out, int threads, const std::string& extra = "") {
  return small_checkpointed_run(out, threads, extra);
}

std::vector<std::string> resume_arguments(const fs::path& dir, int threads) {
  return {POLYDEM_SOLVE_BIN, "--resume", dir.string(), "--threads", std::to_string(threads)};
}

std::set<std::string> vtus_on_disk(const fs::path& dir) {
  std::set<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.path().extension() == ".vtu" || e.path().extension() == ".tmp")
      names.insert(e.path().filename().string());
  }
  return names;
}

class CheckpointCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    root_ = fs::temp_directory_path() / ("polydem_checkpoint_cli_" + std::to_string(::getpid()));
    fs::remove_all(root_);
    fs::create_directories(root_);
    reference_ = root_ / "reference";
    reference_code_ = run_solve(run_arguments(reference_, 1), root_ / "reference.err");
  }
  static void TearDownTestSuite() { fs::remove_all(root_); }
  void SetUp() override {
    ASSERT_EQ(reference_code_, 0) << read_text(root_ / "reference.err");
    scratch_ = root_ / ::testing::UnitTest::GetInstance()->current_test_info()->name();
    fs::remove_all(scratch_);
    fs::create_directories(scratch_);
  }
  fs::path run_dir() const { return scratch_ / "run"; }
  fs::path err() const { return scratch_ / "solve.err"; }

  // Waits until the run has a checkpoint and at least `frames` frames.
  void wait_for(SolveProcess& p, int frames) {
    ASSERT_TRUE(wait_for_checkpoint(p, run_dir(), frames))
        << "no checkpoint and " << frames << " frames within 120 s: " << p.errors();
  }

  // Resumes the run and compares everything with the uninterrupted reference; returns the hash.
  std::string resume_and_compare(int threads, const std::string& what) {
    const int code = run_solve(resume_arguments(run_dir(), threads), err());
    EXPECT_EQ(code, 0) << what << ": " << read_text(err());
    const Json resumed = Json::parse(read_text(run_dir() / "run.json"));
    const Json reference = Json::parse(read_text(reference_ / "run.json"));
    EXPECT_EQ(resumed.at("status"), "finished") << what;
    EXPECT_EQ(resumed.at("state_hash"), reference.at("state_hash")) << what;
    EXPECT_EQ(resumed.at("steps"), reference.at("steps")) << what;
    EXPECT_EQ(resumed.at("frames"), reference.at("frames")) << what;
    EXPECT_GE(resumed.at("resumed").at("count").get<int>(), 1) << what;
    for (const char* file : {"run.pvd", "particles.pvd", "walls.pvd", "mass.csv"})
      EXPECT_TRUE(read_text(run_dir() / file) == read_text(reference_ / file))
          << what << ": " << file << " differs";
    EXPECT_EQ(vtus_on_disk(run_dir()), vtus_on_disk(reference_)) << what;
    const std::vector<std::string> frames = frames_listed(reference_ / "particles.pvd");
    EXPECT_TRUE(read_text(run_dir() / frames.back()) == read_text(reference_ / frames.back()))
        << what << ": the last frame differs";
    EXPECT_FALSE(fs::exists(run_dir() / "checkpoint.bin")) << what << ": a finished run keeps no checkpoint";
    return resumed.at("state_hash").get<std::string>();
  }

  static fs::path root_, reference_;
  static int reference_code_;
  fs::path scratch_;
};

fs::path CheckpointCli::root_, CheckpointCli::reference_;
int CheckpointCli::reference_code_ = -1;

TEST_F(CheckpointCli, SigtermWritesACheckpointAndTheResumedRunEndsAsTheUninterruptedOne) {
  for (const int threads : {1, 2}) {
    fs::remove_all(run_dir());
    SolveProcess p;
    p.start(run_arguments(run_dir(), 3 - threads), "/dev/null", err());
    wait_for(p, 20);
    const int status = p.stop(SIGTERM);
    ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 143) << p.errors();
    const Json j = Json::parse(read_text(run_dir() / "run.json"));
    EXPECT_EQ(j.at("status"), "interrupted");
    EXPECT_EQ(j.at("checkpoint").at("step"), j.at("steps")) << "the checkpoint is of the state it stopped in";
    std::cout << "SIGTERM at step " << j.at("steps") << ", resumed at " << threads
              << " threads: " << resume_and_compare(threads, "SIGTERM, resumed at " + std::to_string(threads))
              << "\n";
  }
}

TEST_F(CheckpointCli, SigkillAtAnyMomentThenResumeEndsAsTheUninterruptedRun) {
  int k = 0;
  for (const int delay_ms : {0, 4, 13, 31}) {
    fs::remove_all(run_dir());
    const int threads = 1 + (k++ % 2);
    SolveProcess p;
    p.start(run_arguments(run_dir(), 3 - threads), "/dev/null", err());
    wait_for(p, 10);
    std::this_thread::sleep_for(std::chrono::milliseconds(delay_ms));
    const int status = p.stop(SIGKILL);
    ASSERT_TRUE(WIFSIGNALED(status));
    const Json j = Json::parse(read_text(run_dir() / "run.json"));
    const std::string what = "SIGKILL " + std::to_string(delay_ms) + " ms after frame 10, resumed at " +
                             std::to_string(threads) + " threads";
    std::cout << what << " (run.json at step " << j.at("steps") << ", checkpoint at step "
              << (j.contains("checkpoint") ? j["checkpoint"]["step"] : Json("?"))
              << "): " << resume_and_compare(threads, what) << "\n";
  }
}

// strace kills at exactly the k-th rename: a frame is seven (two VTUs, three collections, mass.csv,
// run.json), a checkpoint two (checkpoint.bin, then run.json), so k over a stretch of the run kills in
// every file of a frame and of a checkpoint. Before the first checkpoint there is nothing to resume from:
// refused with a message saying so.
TEST_F(CheckpointCli, SigkillAtEachRenameThenResumeEndsAsTheUninterruptedRun) {
  if (std::system("command -v strace >/dev/null 2>&1") != 0)
    GTEST_SKIP() << "strace is not installed (Debian: apt-get install strace)";
  for (int k : {3, 30, 31, 32, 33, 34, 35, 36, 37, 38}) {
    fs::remove_all(run_dir());
    std::vector<std::string> arguments = killed_at_rename(k);
    for (const std::string& a : run_arguments(run_dir(), 1)) arguments.push_back(a);
    ASSERT_NE(run_solve(arguments, err()), 0) << "not killed at rename " << k;
    const std::string what = "SIGKILL at rename " + std::to_string(k);
    if (!fs::exists(run_dir() / "checkpoint.bin")) {
      EXPECT_EQ(k, 3) << what << ": no checkpoint yet";
      EXPECT_EQ(run_solve(resume_arguments(run_dir(), 2), err()), 2) << what;
      EXPECT_NE(read_text(err()).find("no checkpoint to resume from"), std::string::npos) << read_text(err());
      continue;
    }
    std::cout << what << ", resumed at 2 threads: " << resume_and_compare(2, what) << "\n";
  }
}

class CheckpointCliRefusal : public CheckpointCli {
 protected:
  void SetUp() override {
    CheckpointCli::SetUp();
    SolveProcess p;
    p.start(run_arguments(run_dir(), 1), "/dev/null", err());
    wait_for(p, 5);
    ASSERT_EQ(WEXITSTATUS(p.stop(SIGTERM)), 143);
    bytes_ = read_text(run_dir() / "checkpoint.bin");
    ASSERT_GT(bytes_.size(), 32u);
  }
  // Exit code and message of a resume.
  std::pair<int, std::string> resume(const std::vector<std::string>& extra = {}) {
    std::vector<std::string> a = resume_arguments(run_dir(), 1);
    a.insert(a.end(), extra.begin(), extra.end());
    const int code = run_solve(a, err());
    return {code, read_text(err())};
  }
  void expect_refused(const std::string& message, const std::vector<std::string>& extra = {}) {
    const auto [code, text] = resume(extra);
    EXPECT_EQ(code, 2) << text;
    EXPECT_NE(text.find(message), std::string::npos) << text;
    EXPECT_EQ(Json::parse(read_text(run_dir() / "run.json")).at("status"), "interrupted")
        << "touched the run";
  }
  std::string bytes_;
};

TEST_F(CheckpointCliRefusal, ACorruptCheckpoint) {
  std::string bytes = bytes_;
  bytes[bytes.size() / 2] ^= 0x01;
  write_bytes(run_dir() / "checkpoint.bin", bytes);
  expect_refused("corrupt checkpoint");
}

TEST_F(CheckpointCliRefusal, ATruncatedCheckpoint) {
  write_bytes(run_dir() / "checkpoint.bin", bytes_.substr(0, bytes_.size() * 2 / 3));
  expect_refused("truncated checkpoint");
}

TEST_F(CheckpointCliRefusal, ACheckpointOfAnotherScene) {
  expect_refused("written for another scene",
                 {std::string(POLYDEM_SOURCE_DIR) + "/hoppers/design1.cfg", "--set", "fill.mass=0.1", "--set",
                  "stop.enabled=false", "--set", "output.checkpoint_interval=1e-6", "--end-time", "0.4",
                  "--frame-interval", "0.002", "--set", "fill.seed=2"});
}

// Another binary, made by editing the binary hash the checkpoint records (and its checksum).
TEST_F(CheckpointCliRefusal, ACheckpointOfAnotherBinary) {
  const Json j = Json::parse(read_text(run_dir() / "run.json"));
  const std::string hash = j.at("provenance").at("binary_hash");
  ASSERT_EQ(hash.size(), 16u);
  std::string bytes = bytes_;
  const std::size_t at = bytes.find(hash);
  ASSERT_NE(at, std::string::npos);
  bytes.replace(at, hash.size(), "0123456789abcdef");
  reseal_checkpoint(bytes);
  write_bytes(run_dir() / "checkpoint.bin", bytes);
  expect_refused("written by another binary");
}

TEST_F(CheckpointCliRefusal, AFinishedRun) {
  ASSERT_EQ(run_solve(resume_arguments(run_dir(), 1), err()), 0) << read_text(err());
  const auto [code, text] = resume();
  EXPECT_EQ(code, 2);
  EXPECT_NE(text.find("the run has finished"), std::string::npos) << text;
}

TEST_F(CheckpointCliRefusal, ARunStillRunning) {
  SolveProcess live;
  live.start(resume_arguments(run_dir(), 1), "/dev/null", scratch_ / "live.err");
  // Wait until the live resume has rewritten run.json with its own process.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (std::chrono::steady_clock::now() < deadline && live.running()) {
    const Json j = Json::parse(read_text(run_dir() / "run.json"));
    if (j.at("status") == "running" && j.at("process").at("pid").get<long long>() == live.pid()) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  ASSERT_TRUE(live.running()) << "the resumed run ended before the test could try a second resume";
  ::kill(live.pid(), SIGSTOP);  // alive, but it cannot finish meanwhile
  const auto [code, text] = resume();
  EXPECT_EQ(code, 2);
  EXPECT_NE(text.find("the run is still running (pid " + std::to_string(live.pid())), std::string::npos)
      << text;
  live.stop(SIGKILL);
}

// A run stopped by SIGTERM while the flow stop measures its window (position snapshots, the idle clock
// and the energies are in the checkpoint) stops, once resumed, at the record the uninterrupted run stopped
// at, with the same evidence. 1.5 kg of spheres behind an orifice narrower than a sphere: the flow
// "stops" 0.2 s after the margin once the bed is still.
TEST(CheckpointCliFlowStop, AResumeInsideTheWindowStopsWhereTheUninterruptedRunStops) {
  const fs::path root =
      fs::temp_directory_path() / ("polydem_checkpoint_flow_stop_" + std::to_string(::getpid()));
  fs::remove_all(root);
  fs::create_directories(root);
  auto arguments = [&](const fs::path& out) {
    std::vector<std::string> a = {POLYDEM_SOLVE_BIN,
                                  std::string(POLYDEM_SOURCE_DIR) + "/hoppers/design1.cfg"};
    std::vector<std::string> sets = clogged_hopper_overrides(2.0);
    sets.insert(sets.end(), {"output.checkpoint_interval=1e-6", "output.frame_interval=0.01"});
    for (const std::string& o : sets) a.insert(a.end(), {"--set", o});
    a.insert(a.end(), {"--threads", "1", "--out", out.string()});
    return a;
  };
  ASSERT_EQ(run_solve(arguments(root / "reference"), root / "reference.err"), 0)
      << read_text(root / "reference.err");
  const Json reference = Json::parse(read_text(root / "reference" / "run.json"));
  ASSERT_EQ(reference.at("stop").at("reason"), "flow_stopped");
  const double stop_time = reference.at("stop").at("time_s").get<double>();
  // Inside the window: past the first snapshot (at the earliest stop, 0.7 s, minus the idle time) and
  // before the stop.
  const double interrupt_at = stop_time - 0.1;
  ASSERT_GT(interrupt_at, 0.5 + 0.05);

  const fs::path dir = root / "run";
  SolveProcess p;
  p.start(arguments(dir), "/dev/null", root / "run.err");
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(300);
  while (std::chrono::steady_clock::now() < deadline && p.running()) {
    const std::string text = read_text(dir / "run.json");
    if (!text.empty() && Json::parse(text).at("simulated_time_s").get<double>() >= interrupt_at) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  ASSERT_TRUE(p.running()) << "the run ended before it could be interrupted: " << p.errors();
  const int status = p.stop(SIGTERM);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 143) << p.errors();
  const Json stopped = Json::parse(read_text(dir / "run.json"));
  ASSERT_EQ(stopped.at("status"), "interrupted");
  const double at = stopped.at("simulated_time_s").get<double>();
  std::cout << "interrupted at t = " << at << " s, the uninterrupted run stopped at " << stop_time << " s\n";
  ASSERT_LT(at, stop_time) << "interrupted after the stop";

  ASSERT_EQ(run_solve({POLYDEM_SOLVE_BIN, "--resume", dir.string(), "--threads", "2"}, root / "resume.err"),
            0)
      << read_text(root / "resume.err");
  const Json resumed = Json::parse(read_text(dir / "run.json"));
  EXPECT_EQ(resumed.at("state_hash"), reference.at("state_hash"));
  EXPECT_EQ(resumed.at("stop").at("time_s"), reference.at("stop").at("time_s"));
  EXPECT_EQ(resumed.at("stop").at("evidence"), reference.at("stop").at("evidence"));
  EXPECT_TRUE(read_text(dir / "mass.csv") == read_text(root / "reference" / "mass.csv"));
  fs::remove_all(root);
}

}  // namespace
}  // namespace polydem::test
