// polydem-solve's command line as a user meets it: the real binary, its exit codes, its messages and
// what it records in run.json. Runs are tiny (a few bodies, a millisecond of simulated time).
#include <gtest/gtest.h>
#include <tbb/info.h>
#include <unistd.h>

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;

const std::string kDesign1 = std::string(POLYDEM_SOURCE_DIR) + "/hoppers/design1.cfg";
// A run of a few bodies that ends after a millisecond.
const std::string kTiny = kDesign1 + " --set fill.mass=0.1 --end-time 0.001";

struct SolveResult {
  int exit_code = -1;
  std::string out;
  std::string err;
};

std::string read_text(const fs::path& file) {
  std::ifstream in(file);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

class SolveCli : public ::testing::Test {
 protected:
  void SetUp() override {
    scratch_ = fs::temp_directory_path() / ("polydem_solve_cli_" + std::to_string(::getpid()) + "_" +
                                            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(scratch_);
    fs::create_directories(scratch_);
  }
  void TearDown() override { fs::remove_all(scratch_); }

  SolveResult solve(const std::string& arguments) const {
    const fs::path out = scratch_ / "solve.out";
    const fs::path err = scratch_ / "solve.err";
    const std::string command =
        std::string(POLYDEM_SOLVE_BIN) + " " + arguments + " >" + out.string() + " 2>" + err.string();
    const int status = std::system(command.c_str());
    return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, read_text(out), read_text(err)};
  }
  fs::path run_dir() const { return scratch_ / "run"; }

  fs::path scratch_;
};

// "key": value in run.json, as text (one key per line, as nlohmann's dump(2) writes a flat value).
std::string json_value(const std::string& json, const std::string& key) {
  const std::regex pattern("\"" + key + "\": (\"[^\"]*\"|[^,\\n]*)");
  std::smatch match;
  return std::regex_search(json, match, pattern) ? match[1].str() : std::string("(absent)");
}

std::string project_version() {
  const std::string cmake = read_text(fs::path(POLYDEM_SOURCE_DIR) / "CMakeLists.txt");
  std::smatch match;
  return std::regex_search(cmake, match, std::regex(R"(project\(polydem VERSION ([0-9.]+))")) ? match[1].str()
                                                                                              : "(not found)";
}

TEST_F(SolveCli, VersionPrintsTheProjectVersionAndCommit) {
  const SolveResult result = solve("--version");
  EXPECT_EQ(result.exit_code, 0);
  EXPECT_EQ(result.err, "");
  const std::regex line(
      R"(polydem-solve ([0-9.]+) \((git [0-9a-f]{12} when the build was configured|git commit unknown)\)\n)");
  std::smatch match;
  ASSERT_TRUE(std::regex_match(result.out, match, line)) << result.out;
  EXPECT_EQ(match[1].str(), project_version());
  // A build from a git checkout knows its commit.
  if (fs::exists(fs::path(POLYDEM_SOURCE_DIR) / ".git")) {
    EXPECT_NE(result.out.find("(git "), std::string::npos) << result.out;
  }
}

// run.json's provenance names the commit --version prints (the library used to record "unknown").
TEST_F(SolveCli, RunJsonRecordsTheCommitVersionPrints) {
  const SolveResult version = solve("--version");
  std::smatch match;
  const std::regex commit(R"(\(git ([0-9a-f]{12}) when)");
  const std::string expected =
      std::regex_search(version.out, match, commit) ? "\"" + match[1].str() + "\"" : "\"unknown\"";
  ASSERT_EQ(solve(kTiny + " --quiet --out " + run_dir().string()).exit_code, 0);
  EXPECT_EQ(json_value(read_text(run_dir() / "run.json"), "git_commit"), expected);
}

TEST_F(SolveCli, HelpDocumentsVersionAndEveryExitCode) {
  const SolveResult result = solve("--help");
  EXPECT_EQ(result.exit_code, 0);
  for (const char* text : {"--version", "Exit codes:", "  0   success", "  2   bad usage or bad input",
                           "  3   the simulation became unstable", "  70  internal error"}) {
    EXPECT_NE(result.out.find(text), std::string::npos) << text;
  }
}

TEST_F(SolveCli, NegativeThreadsIsBadUsage) {
  const SolveResult result = solve(kTiny + " --threads -1 --out " + run_dir().string());
  EXPECT_EQ(result.exit_code, 2);
  EXPECT_EQ(result.err.rfind("polydem-solve: --threads -1: expected 0", 0), 0u) << result.err;
  EXPECT_FALSE(fs::exists(run_dir()));
  EXPECT_EQ(solve(kTiny + " --threads many --out " + run_dir().string()).exit_code, 2);
  EXPECT_FALSE(fs::exists(run_dir()));
}

// run.json records the threads that ran: TBB never runs more than the machine offers.
TEST_F(SolveCli, MoreThreadsThanCoresRecordsTheCoresUsed) {
  const int available = static_cast<int>(tbb::info::default_concurrency());
  const SolveResult result = solve(kTiny + " --threads 1000000 --out " + run_dir().string());
  ASSERT_EQ(result.exit_code, 0) << result.err;
  EXPECT_NE(result.err.find("--threads 1000000: only " + std::to_string(available) +
                            " cores are available; using " + std::to_string(available)),
            std::string::npos)
      << result.err;
  EXPECT_EQ(json_value(read_text(run_dir() / "run.json"), "threads"), std::to_string(available));
  ASSERT_EQ(solve(kTiny + " --threads 0 --out " + run_dir().string() + " --overwrite").exit_code, 0);
  EXPECT_EQ(json_value(read_text(run_dir() / "run.json"), "threads"), std::to_string(available));
  ASSERT_EQ(solve(kTiny + " --threads 1 --out " + run_dir().string() + " --overwrite").exit_code, 0);
  EXPECT_EQ(json_value(read_text(run_dir() / "run.json"), "threads"), "1");
}

// --end-time 1e-7 used to reach the loader as "0.000000" (std::to_string) and be refused as "value 0";
// option values now reach the scene exactly (run.json holds them as JSON numbers that round-trip).
TEST_F(SolveCli, TimeOptionsReachTheSceneExactly) {
  SolveResult result =
      solve(kDesign1 + " --set fill.mass=0.1 --end-time 1e-7 --quiet --out " + run_dir().string());
  EXPECT_EQ(result.exit_code, 0) << result.err;
  EXPECT_EQ(result.err.find("value 0"), std::string::npos) << result.err;
  EXPECT_EQ(json_value(read_text(run_dir() / "run.json"), "time.end_time"), "1e-07");

  result = solve(kDesign1 +
                 " --set fill.mass=0.1 --end-time 0.00123456789012345 --frame-interval "
                 "0.000987654321098765 --quiet --overwrite --out " +
                 run_dir().string());
  ASSERT_EQ(result.exit_code, 0) << result.err;
  const std::string json = read_text(run_dir() / "run.json");
  EXPECT_EQ(json_value(json, "time.end_time"), "0.00123456789012345");
  EXPECT_EQ(json_value(json, "output.frame_interval"), "0.000987654321098765");
}

// run.json counts the poured bodies that have entered, beside those the scene schedules: a run that ends
// before its pour (or fails at the gate) must not report the schedule as its fill. A small box whose
// lattice holds 111 of 193 spheres, the rest poured once the bed settles (tests/solver/pour_test.cpp).
TEST_F(SolveCli, RunJsonCountsThePouredBodiesThatEntered) {
  const SolveResult result = solve(
      kDesign1 +
      " --set hopper.width=0.2 --set hopper.depth=0.1 --set hopper.height=0.4 --set hopper.orifice_width=0.06"
      " --set hopper.orifice_depth=0.06 --set fill.mass=1.5 --set fill.spacing_factor=1.6"
      " --set hopper.gate_open_start=0.7 --set hopper.gate_open_end=0.8 --end-time 0.001 --quiet --out " +
      run_dir().string());
  ASSERT_EQ(result.exit_code, 0) << result.err;
  const std::string json = read_text(run_dir() / "run.json");
  EXPECT_EQ(json_value(json, "bodies_initial"), "111");
  EXPECT_EQ(json_value(json, "bodies_pour_scheduled"), "82");
  EXPECT_EQ(json_value(json, "bodies_poured"), "0");
}

TEST_F(SolveCli, BadInputIsExitTwoWithOneMessage) {
  const std::string out = " --out " + run_dir().string();
  for (const std::string& arguments :
       {std::string("--no-such-option"), std::string(""), "/no/such/scene.cfg" + out,
        kTiny + " --set no.such_key=1" + out, kTiny + " --set particles.density=-1" + out,
        kTiny + " --end-time soon" + out, kTiny + " --end-time -1" + out}) {
    const SolveResult result = solve(arguments);
    EXPECT_EQ(result.exit_code, 2) << arguments << "\n" << result.err;
    EXPECT_EQ(result.err.rfind("polydem-solve: ", 0), 0u) << arguments << "\n" << result.err;
    EXPECT_EQ(result.err.find('\n'), result.err.size() - 1) << "one line: " << result.err;
    EXPECT_FALSE(fs::exists(run_dir())) << arguments;
  }
}

// An output directory that cannot be made is a bad --out, not an internal error.
TEST_F(SolveCli, UnusableOutputDirectoryIsExitTwo) {
  std::ofstream(scratch_ / "a_file") << "in the way\n";
  const SolveResult result = solve(kTiny + " --quiet --out " + (scratch_ / "a_file" / "run").string());
  EXPECT_EQ(result.exit_code, 2) << result.err;
  EXPECT_NE(result.err.find("a_file"), std::string::npos) << result.err;
}

// An existing directory that refuses new files (/proc/self: even root cannot create one there) is a
// bad --out found before the run, not a write error at the first frame.
TEST_F(SolveCli, UnwritableExistingOutputDirectoryIsExitTwo) {
  const SolveResult result = solve(kTiny + " --quiet --out /proc/self");
  EXPECT_EQ(result.exit_code, 2) << result.err;
  EXPECT_NE(result.err.find("/proc/self: output directory is not writable"), std::string::npos) << result.err;
}

TEST_F(SolveCli, HelpDocumentsOutputFailureAndSignals) {
  const SolveResult result = solve("--help");
  for (const char* text : {"  74  an output file could not be written",
                           "  130 stopped by SIGINT, 143 by SIGTERM", "--log-interval"}) {
    EXPECT_NE(result.out.find(text), std::string::npos) << text;
  }
}

// With stderr in a file the progress line (carriage returns) is off, and a log line per --log-interval
// takes its place: time, step, rate, bodies, mass in the hopper, elapsed, and the time to the end time.
TEST_F(SolveCli, LogLinesWhenStderrIsNotATerminal) {
  const std::string run =
      kDesign1 + " --set fill.mass=0.1 --end-time 0.01 --threads 1 --out " + run_dir().string();
  SolveResult result = solve(run + " --log-interval 1e-9");
  ASSERT_EQ(result.exit_code, 0) << result.err;
  EXPECT_EQ(result.err.find('\r'), std::string::npos);
  const std::regex line(
      R"(polydem-solve: t = ([0-9.]+) / 0\.0100 s \| step ([0-9]+) \| [0-9]+ steps/s \| 13 bodies \| in hopper )"
      R"(0\.101 kg \| elapsed [0-9]+s \| end time in [0-9]+s at this rate)");
  std::istringstream lines(result.err);
  std::string text;
  std::vector<long long> steps;
  while (std::getline(lines, text)) {
    std::smatch match;
    if (std::regex_match(text, match, line)) steps.push_back(std::stoll(match[2].str()));
  }
  // The clock is read every 256 steps; 810 steps give three lines.
  EXPECT_EQ(steps, (std::vector<long long>{256, 512, 768})) << result.err;

  for (const std::string& options :
       {std::string(" --overwrite"), std::string(" --overwrite --log-interval 0"),
        std::string(" --overwrite --quiet --log-interval 1e-9")}) {
    result = solve(run + options);
    ASSERT_EQ(result.exit_code, 0) << result.err;
    EXPECT_EQ(result.err.find("steps/s |"), std::string::npos) << options << "\n" << result.err;
  }
  for (const char* bad : {"-1", "nan", "soon"}) {
    result = solve(run + " --overwrite --log-interval " + bad);
    EXPECT_EQ(result.exit_code, 2) << bad;
    EXPECT_NE(result.err.find("--log-interval"), std::string::npos) << result.err;
  }
}

}  // namespace
