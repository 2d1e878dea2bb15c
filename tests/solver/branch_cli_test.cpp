// polydem-solve --branch on the real binary (branch.hpp): a new run from another run's checkpoint.
// - With nothing changed it ends as the uninterrupted run: the same state hash, and run.pvd,
//   particles.pvd, walls.pvd, mass.csv and the last frame byte for byte; the parent is left as it was.
// - With branchable keys changed (sleeping on, a later end time) it runs on from the parent's state: the
//   mass.csv rows up to the branch point and the frames before it are the parent's, run.json records the
//   parent and each changed key with both values.
// - A branch stopped and resumed keeps its record and ends as the branch that was not stopped.
// - A key that made the state (the friction, the flow stop's idle time, the frame interval) is refused
//   with exit 2, naming it, and no directory is made; so are a branch without --out, into its parent,
//   from another scene file, from a run without a checkpoint, and from one missing a listed frame.
#include <gtest/gtest.h>

#include <algorithm>

#include <nlohmann/json.hpp>

#include "polydem/branch.hpp"
#include "solve_process.hpp"

namespace polydem::test {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;

// The checkpoint tests' small sphere run (solve_process.hpp), at one thread.
std::vector<std::string> run_arguments(const fs::path& out) {
  return small_checkpointed_run(out, 1);
}

std::vector<std::string> branch_arguments(const fs::path& parent, const fs::path& out,
                                          const std::vector<std::string>& extra = {}) {
  std::vector<std::string> a = {POLYDEM_SOLVE_BIN, "--branch", parent.string(), "--out", out.string(),
                                "--threads",       "2"};
  a.insert(a.end(), extra.begin(), extra.end());
  return a;
}

class BranchCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    root_ = fs::temp_directory_path() / ("polydem_branch_cli_" + std::to_string(::getpid()));
    fs::remove_all(root_);
    fs::create_directories(root_);
    reference_code_ = run_solve(run_arguments(root_ / "reference"), root_ / "reference.err");
    // The parent: the same run stopped by SIGTERM after 20 frames, which leaves its checkpoint.
    SolveProcess p;
    p.start(run_arguments(root_ / "parent"), "/dev/null", root_ / "parent.err");
    wait_for_checkpoint(p, root_ / "parent", 20);  // SetUp checks the exit: 143, stopped by SIGTERM
    parent_status_ = p.stop(SIGTERM);
  }
  static void TearDownTestSuite() { fs::remove_all(root_); }
  void SetUp() override {
    ASSERT_EQ(reference_code_, 0) << read_text(root_ / "reference.err");
    ASSERT_TRUE(WIFEXITED(parent_status_) && WEXITSTATUS(parent_status_) == 143)
        << read_text(root_ / "parent.err");
  }
  static fs::path parent() { return root_ / "parent"; }
  static fs::path reference() { return root_ / "reference"; }
  static Json json(const fs::path& dir) { return Json::parse(read_text(dir / "run.json")); }
  // Exit code and stderr of a branch into root_/name.
  static std::pair<int, std::string> branch(const std::string& name, const std::vector<std::string>& extra) {
    const fs::path err = root_ / (name + ".err");
    const int code = run_solve(branch_arguments(parent(), root_ / name, extra), err);
    return {code, read_text(err)};
  }

  static fs::path root_;
  static int reference_code_, parent_status_;
};

fs::path BranchCli::root_;
int BranchCli::reference_code_ = -1, BranchCli::parent_status_ = -1;

TEST_F(BranchCli, WithNothingChangedItEndsAsTheUninterruptedRun) {
  const std::string parent_json = read_text(parent() / "run.json");
  const std::string parent_checkpoint = read_text(parent() / "checkpoint.bin");
  const auto [code, text] = branch("same", {});
  ASSERT_EQ(code, 0) << text;
  const fs::path dir = root_ / "same";
  const Json b = json(dir), r = json(reference());
  EXPECT_EQ(b.at("status"), "finished");
  EXPECT_EQ(b.at("state_hash"), r.at("state_hash"));
  EXPECT_EQ(b.at("steps"), r.at("steps"));
  EXPECT_EQ(b.at("frames"), r.at("frames"));
  for (const char* file : {"run.pvd", "particles.pvd", "walls.pvd", "mass.csv"})
    EXPECT_TRUE(read_text(dir / file) == read_text(reference() / file)) << file << " differs";
  const std::vector<std::string> frames = frames_listed(reference() / "particles.pvd");
  EXPECT_TRUE(read_text(dir / frames.back()) == read_text(reference() / frames.back())) << "last frame";
  EXPECT_TRUE(b.at("branched_from").at("changed").empty()) << b.at("branched_from");
  EXPECT_FALSE(b.contains("resumed")) << "a branch is a new run, not a resume";
  // The parent is read, never written.
  EXPECT_EQ(read_text(parent() / "run.json"), parent_json);
  EXPECT_TRUE(read_text(parent() / "checkpoint.bin") == parent_checkpoint);
}

TEST_F(BranchCli, ChangedKeysRunOnFromTheParentsStateAndAreRecorded) {
  const auto [code, text] = branch("sleep", {"--set", "world.sleep=on", "--end-time", "0.5"});
  ASSERT_EQ(code, 0) << text;
  const fs::path dir = root_ / "sleep";
  const Json b = json(dir), p = json(parent());
  EXPECT_EQ(b.at("status"), "finished");
  EXPECT_NEAR(b.at("simulated_time_s").get<double>(), 0.5, 1e-9);
  const Json& from = b.at("branched_from");
  EXPECT_EQ(from.at("run"), parent().string());
  EXPECT_EQ(from.at("step"), p.at("checkpoint").at("step"));
  EXPECT_EQ(from.at("changed"), (Json{"time.end_time: 0.4 -> 0.5", "world.sleep: off -> on"})) << from;
  EXPECT_EQ(from.at("binary_hash"), p.at("provenance").at("binary_hash"));
  EXPECT_EQ(b.at("scene").at("world.sleep"), true) << "the resolved scene says what ran";
  // Up to the branch point the series are the parent's: mass.csv's rows and the frames before it.
  const std::string parent_mass = read_text(parent() / "mass.csv");
  const std::string branch_mass = read_text(dir / "mass.csv");
  const std::size_t rows = static_cast<std::size_t>(p.at("checkpoint").at("simulated_time_s").get<double>() /
                                                    1e-3);  // output.mass_interval
  std::size_t cut = 0;
  for (std::size_t k = 0; k <= rows; ++k) cut = parent_mass.find('\n', cut) + 1;  // header + rows
  EXPECT_EQ(branch_mass.substr(0, cut), parent_mass.substr(0, cut));
  EXPECT_GT(branch_mass.size(), parent_mass.size()) << "the branch ran on to 0.5 s";
  const std::vector<std::string> frames = frames_listed(dir / "particles.pvd");
  EXPECT_EQ(static_cast<int>(frames.size()), b.at("frames").get<int>());
  EXPECT_TRUE(read_text(dir / frames[10]) == read_text(parent() / frames[10])) << "frame 10";
}

// A branch stopped by SIGTERM and resumed keeps its branch record (the checkpoint carries it) and ends
// as the branch that was not stopped.
TEST_F(BranchCli, AResumedBranchKeepsItsRecordAndEndsAsTheUninterruptedBranch) {
  const std::vector<std::string> changes = {"--set", "world.sleep=on", "--end-time", "0.5"};
  const auto [code, text] = branch("whole", changes);
  ASSERT_EQ(code, 0) << text;
  const fs::path dir = root_ / "stopped";
  SolveProcess p;
  p.start(branch_arguments(parent(), dir, changes), "/dev/null", root_ / "stopped.err");
  const int parent_frames = json(parent()).at("frames").get<int>();
  ASSERT_TRUE(wait_for_checkpoint(p, dir, parent_frames + 40)) << read_text(root_ / "stopped.err");
  ASSERT_EQ(WEXITSTATUS(p.stop(SIGTERM)), 143) << read_text(root_ / "stopped.err");
  ASSERT_EQ(run_solve({POLYDEM_SOLVE_BIN, "--resume", dir.string(), "--threads", "1"}, root_ / "resumed.err"),
            0)
      << read_text(root_ / "resumed.err");
  const Json resumed = json(dir), whole = json(root_ / "whole");
  EXPECT_EQ(resumed.at("state_hash"), whole.at("state_hash"));
  EXPECT_EQ(resumed.at("branched_from"), whole.at("branched_from"));
  EXPECT_EQ(resumed.at("resumed").at("count"), 1);
  EXPECT_TRUE(read_text(dir / "mass.csv") == read_text(root_ / "whole" / "mass.csv"));
}

// A finished run keeps its final state: a branch of the 0.4 s run to 0.5 s ends as a run made to 0.5 s
// from the start.
TEST_F(BranchCli, AFinishedRunGoesOnFromItsFinalState) {
  ASSERT_TRUE(fs::exists(reference() / "final_state.bin"));
  EXPECT_FALSE(fs::exists(reference() / "checkpoint.bin"));
  std::vector<std::string> direct = small_checkpointed_run(root_ / "direct", 1);
  *(std::find(direct.begin(), direct.end(), "--end-time") + 1) = "0.5";
  ASSERT_EQ(run_solve(direct, root_ / "direct.err"), 0) << read_text(root_ / "direct.err");
  ASSERT_EQ(
      run_solve(branch_arguments(reference(), root_ / "longer", {"--end-time", "0.5"}), root_ / "longer.err"),
      0)
      << read_text(root_ / "longer.err");
  const Json b = json(root_ / "longer"), d = json(root_ / "direct");
  EXPECT_EQ(b.at("state_hash"), d.at("state_hash"));
  EXPECT_EQ(b.at("steps"), d.at("steps"));
  EXPECT_EQ(b.at("branched_from").at("changed"), Json{"time.end_time: 0.4 -> 0.5"});
  for (const char* file : {"run.pvd", "mass.csv"})
    EXPECT_TRUE(read_text(root_ / "longer" / file) == read_text(root_ / "direct" / file))
        << file << " differs";
}

TEST_F(BranchCli, AKeyThatMadeTheStateIsRefusedAndNothingIsWritten) {
  for (const std::vector<std::string>& extra : {std::vector<std::string>{"--set", "particles.friction=0.4"},
                                                std::vector<std::string>{"--set", "stop.idle_time=2"},
                                                std::vector<std::string>{"--frame-interval", "0.004"}}) {
    const auto [code, text] = branch("refused", extra);
    EXPECT_EQ(code, 2) << text;
    EXPECT_NE(text.find("a branch may change only"), std::string::npos) << text;
    const std::string key =
        extra[0] == "--set" ? extra[1].substr(0, extra[1].find('=')) : std::string("output.frame_interval");
    EXPECT_NE(text.find(key + ": "), std::string::npos) << "names the key: " << text;
    EXPECT_FALSE(fs::exists(root_ / "refused")) << "a refused branch left a directory";
  }
}

TEST_F(BranchCli, UsageErrorsAreRefused) {
  auto expect = [](const std::vector<std::string>& arguments, const std::string& message) {
    const fs::path err = root_ / "usage.err";
    EXPECT_EQ(run_solve(arguments, err), 2) << read_text(err);
    EXPECT_NE(read_text(err).find(message), std::string::npos) << read_text(err);
  };
  expect({POLYDEM_SOLVE_BIN, "--branch", parent().string()}, "give it --out NEW_DIR");
  expect({POLYDEM_SOLVE_BIN, "--branch", parent().string(), "--resume", parent().string(), "--out", "x"},
         "and not --resume");
  expect(branch_arguments(parent(), parent()), "not its parent's");
  fs::create_directories(root_ / "not_a_run");
  expect(branch_arguments(root_ / "not_a_run", root_ / "from_nothing"),
         "no checkpoint.bin or final_state.bin");
  std::vector<std::string> other = branch_arguments(parent(), root_ / "other_scene");
  other.insert(other.begin() + 1, std::string(POLYDEM_SOURCE_DIR) + "/hoppers/design2.cfg");
  expect(other, "a branch runs its parent's scene file");
  EXPECT_FALSE(fs::exists(root_ / "other_scene"));
  // A parent missing a frame its checkpoint lists: refused before anything is written.
  const fs::path thin = root_ / "thin_parent";
  fs::create_directories(thin);
  for (const auto& e : fs::directory_iterator(parent()))
    if (e.path().filename() != "particles_000003.vtu") fs::copy_file(e.path(), thin / e.path().filename());
  expect(branch_arguments(thin, root_ / "from_thin"), "particles_000003.vtu: missing");
  EXPECT_FALSE(fs::exists(root_ / "from_thin"));
}

// A branch with sleeping off wakes every body of a parent that slept (nothing would wake it otherwise),
// and one with sleeping on keeps the parent's sleepers and their clocks.
TEST(BranchState, SleepingOffWakesEveryBody) {
  Checkpoint c;
  c.world.asleep = {1, 0, 1};
  c.world.slow_time = {0.25, 0.0, 0.5};
  Scene scene;
  scene.sleep.enabled = true;
  adapt_to_branch(c, scene);
  EXPECT_EQ(c.world.asleep, (std::vector<std::uint8_t>{1, 0, 1}));
  EXPECT_EQ(c.world.slow_time, (std::vector<double>{0.25, 0.0, 0.5}));
  scene.sleep.enabled = false;
  adapt_to_branch(c, scene);
  EXPECT_EQ(c.world.asleep, (std::vector<std::uint8_t>{0, 0, 0}));
  EXPECT_EQ(c.world.slow_time, (std::vector<double>{0.0, 0.0, 0.0}));
}

}  // namespace
}  // namespace polydem::test
