// The disk filling up mid-run, as the real polydem-solve meets it: the child runs under a file-size limit
// (RLIMIT_FSIZE, set between fork and exec), so the first file to outgrow it fails with EFBIG exactly as
// a full disk fails with ENOSPC. mass.csv is rewritten whole at every frame and grows by a row per step
// here, so it is the file that outgrows the limit, after a few frames are on disk. What must hold
// (solver/DESIGN.md, "Run lifecycle"): exit 74 with a message naming the file, no temporary left, every file
// on disk whole, run.json saying the run failed and why.
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>
#include <vtkNew.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLUnstructuredGridReader.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;

std::string read_text(const fs::path& file) {
  std::ifstream in(file);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

class RunDiskFull : public ::testing::Test {
 protected:
  void SetUp() override {
    scratch_ = fs::temp_directory_path() / ("polydem_run_disk_full_" + std::to_string(::getpid()) + "_" +
                                            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(scratch_);
    fs::create_directories(scratch_);
  }
  void TearDown() override { fs::remove_all(scratch_); }

  // Runs polydem-solve into `out` with the file-size limit `limit` bytes (0: none); the exit code, or
  // -1 when the child died of a signal (SIGXFSZ, had it not been ignored).
  int solve(const fs::path& out, rlim_t limit) const {
    const std::string err = (scratch_ / "solve.err").string();
    const std::vector<std::string> arguments{POLYDEM_SOLVE_BIN,
                                             std::string(POLYDEM_SOURCE_DIR) + "/hoppers/design1.cfg",
                                             "--set",
                                             "fill.mass=0.1",
                                             "--set",
                                             "output.mass_interval=1e-6",
                                             "--end-time",
                                             "0.02",
                                             "--frame-interval",
                                             "0.002",
                                             "--threads",
                                             "1",
                                             "--quiet",
                                             "--out",
                                             out.string()};
    const pid_t child = ::fork();
    if (child == 0) {
      if (!std::freopen("/dev/null", "w", stdout) || !std::freopen(err.c_str(), "w", stderr)) _exit(127);
      if (limit > 0) {
        const rlimit r{limit, limit};
        if (::setrlimit(RLIMIT_FSIZE, &r) != 0) _exit(127);
      }
      std::vector<char*> argv;
      for (const std::string& a : arguments) argv.push_back(const_cast<char*>(a.c_str()));
      argv.push_back(nullptr);
      ::execv(argv[0], argv.data());
      _exit(127);
    }
    int status = 0;
    ::waitpid(child, &status, 0);
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }
  std::string err() const { return read_text(scratch_ / "solve.err"); }

  fs::path scratch_;
};

bool readable(const fs::path& file) {
  vtkNew<vtkXMLUnstructuredGridReader> reader;
  reader->SetFileName(file.string().c_str());
  reader->Update();
  return reader->GetErrorCode() == 0 && reader->GetOutput()->GetNumberOfPoints() > 0;
}

TEST_F(RunDiskFull, AFileOverTheLimitIsExit74NamingItAndLeavesWholeFiles) {
  // The unlimited run gives the sizes: the limit lies above every file but mass.csv's final size.
  const fs::path reference = scratch_ / "reference";
  ASSERT_EQ(solve(reference, 0), 0) << err();
  std::uintmax_t largest_other = 0;
  for (const auto& entry : fs::directory_iterator(reference)) {
    // final_state.bin (a copy of the state and of mass.csv's rows) is written only at the end, which
    // the limited run does not reach.
    if (entry.path().filename() != "mass.csv" && entry.path().filename() != "final_state.bin")
      largest_other = std::max(largest_other, entry.file_size());
  }
  const std::uintmax_t mass_csv = fs::file_size(reference / "mass.csv");
  const rlim_t limit = 2 * largest_other;
  ASSERT_GT(mass_csv, 2 * limit) << "the scene no longer makes mass.csv the largest file";

  const fs::path run = scratch_ / "run";
  EXPECT_EQ(solve(run, limit), 74) << err();
  const std::string message = err();
  EXPECT_NE(
      message.find("polydem-solve: error: " + (run / "mass.csv").string() + ": cannot write: File too large"),
      std::string::npos)
      << message;

  // Nothing half-written: no temporary, mass.csv the last whole version, every frame readable and listed.
  std::set<std::string> vtus;
  for (const auto& entry : fs::directory_iterator(run)) {
    EXPECT_NE(entry.path().extension(), ".tmp") << entry.path();
    EXPECT_LE(entry.file_size(), limit) << entry.path();
    if (entry.path().extension() == ".vtu") {
      vtus.insert(entry.path().filename().string());
      EXPECT_TRUE(readable(entry.path())) << entry.path();
    }
  }
  const std::string pvd = read_text(run / "run.pvd");
  std::set<std::string> listed;
  const std::regex file(R"(file="([^"]+)\")");
  for (auto it = std::sregex_iterator(pvd.begin(), pvd.end(), file); it != std::sregex_iterator(); ++it)
    listed.insert((*it)[1].str());
  EXPECT_EQ(listed, vtus);
  EXPECT_GE(vtus.size(), 4u) << "the limit should be reached after some frames";
  const std::string csv = read_text(run / "mass.csv");
  ASSERT_FALSE(csv.empty());
  EXPECT_EQ(csv.back(), '\n');
  EXPECT_EQ(csv.rfind("time", 0), 0u);

  const nlohmann::json j = nlohmann::json::parse(read_text(run / "run.json"));
  EXPECT_EQ(j.at("status"), "failed");
  EXPECT_EQ(j.at("error"), (run / "mass.csv").string() + ": cannot write: File too large");
  EXPECT_LT(j.at("simulated_time_s").get<double>(), 0.02);
}

}  // namespace
