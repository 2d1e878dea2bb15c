// `polydem-post zones` through its function, on a small real run made once by polydem-solve (39 spheres
// in design 1, the gate opened at 0.02-0.05 s, 0.3 s simulated): options, exit codes, messages, what is
// written and what is not.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

#include <vtkCellData.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLUnstructuredGridReader.h>

#include "zones_command.hpp"

namespace polydem {
namespace {

namespace fs = std::filesystem;

struct Outcome {
  int exit_code = -1;
  std::string out;
  std::string err;
};

Outcome zones(const std::vector<std::string>& args) {
  std::ostringstream out, err;
  std::streambuf* old_out = std::cout.rdbuf(out.rdbuf());
  std::streambuf* old_err = std::cerr.rdbuf(err.rdbuf());
  Outcome outcome;
  outcome.exit_code = run_zones_command(args);
  std::cout.rdbuf(old_out);
  std::cerr.rdbuf(old_err);
  outcome.out = out.str();
  outcome.err = err.str();
  return outcome;
}

std::string read_text(const fs::path& file) {
  std::ifstream stream(file);
  std::ostringstream text;
  text << stream.rdbuf();
  return text.str();
}

void write_text(const fs::path& file, const std::string& text) {
  std::ofstream stream(file);
  stream << text;
}

// The window and thresholds a 39-body run can answer.
std::vector<std::string> small_run_options() {
  return {"--window-start", "0.05", "--window-length", "0.25",
          "--min-bodies",   "10",   "--min-occupancy", "0.1"};
}

class ZonesCommand : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    root_ = new fs::path(fs::temp_directory_path() / ("zones_command_test_" + std::to_string(::getpid())));
    fs::remove_all(*root_);
    fs::create_directories(*root_);
    const std::string command = std::string(POLYDEM_SOLVE_BIN) + " " + POLYDEM_SOURCE_DIR +
                                "/hoppers/design1.cfg --out " + (*root_ / "tree" / "d1-sphere").string() +
                                " --threads 1 -q --set fill.mass=0.3 --set hopper.gate_open_start=0.02"
                                " --set hopper.gate_open_end=0.05 --end-time 0.3 --frame-interval 0.05";
    ASSERT_EQ(std::system(command.c_str()), 0) << command;
  }
  static void TearDownTestSuite() {
    fs::remove_all(*root_);
    delete root_;
  }
  void SetUp() override {
    // Each test gets its own copy, so outputs and edits do not leak between tests.
    run_ = *root_ / ("run_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(run_);
    fs::copy(*root_ / "tree" / "d1-sphere", run_, fs::copy_options::recursive);
  }
  void TearDown() override { fs::remove_all(run_); }

  std::vector<std::string> on_run(std::vector<std::string> extra) const {
    std::vector<std::string> args = {run_.string()};
    for (const auto& option : small_run_options()) args.push_back(option);
    args.insert(args.end(), extra.begin(), extra.end());
    return args;
  }

  static fs::path* root_;
  fs::path run_;
};

fs::path* ZonesCommand::root_ = nullptr;

TEST_F(ZonesCommand, HelpIsExitZero) {
  const Outcome outcome = zones({"--help"});
  EXPECT_EQ(outcome.exit_code, 0);
  EXPECT_NE(outcome.out.find("Usage: polydem-post zones RUN_DIR"), std::string::npos);
  EXPECT_NE(outcome.out.find("Exit status"), std::string::npos);
}

TEST_F(ZonesCommand, BadUsageIsExitTwoWithOneLine) {
  for (const auto& args : std::vector<std::vector<std::string>>{
           {}, {"--no-such-option", run_.string()}, {run_.string(), "--table", run_.string()}}) {
    const Outcome outcome = zones(args);
    EXPECT_EQ(outcome.exit_code, 2);
    EXPECT_EQ(outcome.err.rfind("polydem-post zones: ", 0), 0u) << outcome.err;
  }
  EXPECT_NE(zones({"--no-such-option", run_.string()}).err.find("no-such-option"), std::string::npos);
}

TEST_F(ZonesCommand, WritesGridSummaryAndFramesWithZones) {
  const Outcome outcome = zones(on_run({}));
  ASSERT_EQ(outcome.exit_code, 0) << outcome.err;
  EXPECT_NE(outcome.out.find("zones result: "), std::string::npos) << outcome.out;
  EXPECT_NE(outcome.out.find("window 0.05-0.3 s (6 frames)"), std::string::npos) << outcome.out;
  const fs::path out = run_ / "zones";
  for (const char* name : {"zones.json", "zone_grid.vti", "bands.csv", "zones.pvd", "particles_000001.vtu",
                           "particles_000006.vtu"}) {
    EXPECT_TRUE(fs::is_regular_file(out / name)) << name;
  }
  EXPECT_FALSE(fs::exists(out / "particles_000000.vtu")) << "t = 0 is outside the window";
  EXPECT_NE(read_text(out / "zones.json").find("\"verdict\""), std::string::npos);

  // Every point and cell of a copy carries a zone, and the copy keeps the frame's own arrays.
  vtkNew<vtkXMLUnstructuredGridReader> reader;
  reader->SetFileName((out / "particles_000001.vtu").c_str());
  reader->Update();
  vtkUnstructuredGrid* grid = reader->GetOutput();
  ASSERT_GT(grid->GetNumberOfPoints(), 0);
  auto* point_zone = grid->GetPointData()->GetArray("zone");
  auto* cell_zone = grid->GetCellData()->GetArray("zone");
  ASSERT_NE(point_zone, nullptr);
  ASSERT_NE(cell_zone, nullptr);
  EXPECT_EQ(point_zone->GetNumberOfTuples(), grid->GetNumberOfPoints());
  EXPECT_EQ(cell_zone->GetNumberOfTuples(), grid->GetNumberOfCells());
  EXPECT_NE(grid->GetPointData()->GetArray("vertical_velocity"), nullptr);
  for (vtkIdType p = 0; p < grid->GetNumberOfPoints(); ++p) {
    const double zone = point_zone->GetComponent(p, 0);
    EXPECT_TRUE(zone >= -1 && zone <= 2) << zone;
  }

  // zones.pvd points at the run's own wall frames, relative to itself.
  const std::string pvd = read_text(out / "zones.pvd");
  EXPECT_NE(pvd.find("file=\"../walls_000001.vtu\""), std::string::npos) << pvd;
}

TEST_F(ZonesCommand, RunningAgainReplacesTheEarlierOutput) {
  ASSERT_EQ(zones(on_run({})).exit_code, 0);
  write_text(run_ / "zones" / "stale.txt", "from an earlier version");
  ASSERT_EQ(zones(on_run({"--no-frames"})).exit_code, 0);
  EXPECT_FALSE(fs::exists(run_ / "zones" / "stale.txt"));
  EXPECT_FALSE(fs::exists(run_ / "zones" / "particles_000001.vtu")) << "--no-frames";
  EXPECT_TRUE(fs::exists(run_ / "zones" / "zones.json"));
}

TEST_F(ZonesCommand, NeverOverwritesADirectoryThatIsNotAZonesOutput) {
  const Outcome outcome = zones(on_run({"--out", run_.string()}));
  EXPECT_EQ(outcome.exit_code, 2);
  EXPECT_NE(outcome.err.find("is not an earlier zones output"), std::string::npos) << outcome.err;
  EXPECT_TRUE(fs::exists(run_ / "run.json"));
  EXPECT_TRUE(fs::exists(run_ / "particles_000000.vtu"));
}

TEST_F(ZonesCommand, NotEnoughBodiesIsExitTwoAndWritesNothing) {
  // 39 bodies, the default minimum is 100.
  const Outcome outcome = zones({run_.string(), "--window-start", "0.05", "--window-length", "0.25"});
  EXPECT_EQ(outcome.exit_code, 2);
  EXPECT_NE(outcome.out.find("zones result: not enough bodies (the hopper holds"), std::string::npos)
      << outcome.out;
  EXPECT_NE(outcome.err.find("not enough bodies for a verdict"), std::string::npos) << outcome.err;
  EXPECT_FALSE(fs::exists(run_ / "zones"));
}

TEST_F(ZonesCommand, TheDefaultWindowPastTheLastFrameIsNamed) {
  // The default window starts 0.5 s after the gate is open (0.55 s); the run ends at 0.3 s.
  const Outcome outcome = zones({run_.string(), "--min-bodies", "10"});
  EXPECT_EQ(outcome.exit_code, 2);
  EXPECT_NE(outcome.err.find("window 0.55-1.55 s is not covered by the frames"), std::string::npos)
      << outcome.err;
  EXPECT_NE(outcome.err.find("t = 0 to 0.3"), std::string::npos) << outcome.err;
}

TEST_F(ZonesCommand, AnUnfinishedRunIsRefused) {
  std::string json = read_text(run_ / "run.json");
  const auto at = json.find("\"finished\"");
  ASSERT_NE(at, std::string::npos);
  json.replace(at, 10, "\"running\"");
  write_text(run_ / "run.json", json);
  const Outcome outcome = zones(on_run({}));
  EXPECT_EQ(outcome.exit_code, 2);
  EXPECT_NE(outcome.err.find("run.json: status is 'running'"), std::string::npos) << outcome.err;
  EXPECT_FALSE(fs::exists(run_ / "zones"));
}

// --allow-unfinished analyses the frames such a run wrote, with a warning, and gives the same verdict
// line as for the finished run (the frames are the same); with --table it is refused.
TEST_F(ZonesCommand, AnUnfinishedRunIsAnalysedWithAllowUnfinished) {
  const Outcome finished = zones(on_run({"--no-frames"}));
  ASSERT_EQ(finished.exit_code, 0) << finished.err;
  std::string json = read_text(run_ / "run.json");
  const auto at = json.find("\"finished\"");
  ASSERT_NE(at, std::string::npos);
  json.replace(at, 10, "\"interrupted\"");
  write_text(run_ / "run.json", json);
  const Outcome refused = zones(on_run({"--no-frames"}));
  EXPECT_EQ(refused.exit_code, 2);
  EXPECT_NE(refused.err.find("--allow-unfinished"), std::string::npos) << refused.err;
  const Outcome allowed = zones(on_run({"--no-frames", "--allow-unfinished"}));
  EXPECT_EQ(allowed.exit_code, 0) << allowed.err;
  EXPECT_NE(allowed.err.find("warning: " + (run_ / "run.json").string() + " says status 'interrupted'"),
            std::string::npos)
      << allowed.err;
  const auto result_line = [](const std::string& out) {
    const auto begin = out.find("zones result: ");
    return begin == std::string::npos ? std::string() : out.substr(begin, out.find('\n', begin) - begin);
  };
  EXPECT_NE(result_line(finished.out), "");
  EXPECT_EQ(result_line(allowed.out), result_line(finished.out));
  const Outcome table = zones({"--table", run_.parent_path().string(), "--allow-unfinished"});
  EXPECT_EQ(table.exit_code, 2);
  EXPECT_NE(table.err.find("--allow-unfinished applies to one run"), std::string::npos) << table.err;
}

TEST_F(ZonesCommand, AMissingRunJsonIsNamed) {
  fs::remove(run_ / "run.json");
  const Outcome outcome = zones(on_run({}));
  EXPECT_EQ(outcome.exit_code, 2);
  EXPECT_NE(outcome.err.find((run_ / "run.json").string() + ": missing"), std::string::npos) << outcome.err;
}

TEST_F(ZonesCommand, TableOverAResultsTree) {
  const fs::path tree = run_.string() + "_tree";
  fs::create_directories(tree / "logs");  // not a run: skipped
  fs::copy(run_, tree / "some-name", fs::copy_options::recursive);
  const fs::path csv = tree / "zones.csv";
  std::vector<std::string> args = {"--table", tree.string(), "--csv", csv.string()};
  for (const auto& option : small_run_options()) args.push_back(option);
  const Outcome outcome = zones(args);
  EXPECT_EQ(outcome.exit_code, 0) << outcome.err;
  EXPECT_EQ(outcome.out.rfind("| shape | design 1 |\n|---|---|\n| sphere | ", 0), 0u) << outcome.out;
  const std::string text = read_text(csv);
  EXPECT_EQ(text.rfind("run,design,shape,verdict,index,", 0), 0u) << text;
  EXPECT_NE(text.find("\nsome-name,1,sphere,"), std::string::npos) << text;

  // Two runs in one cell: both named.
  fs::copy(run_, tree / "another-name", fs::copy_options::recursive);
  const Outcome twice = zones(args);
  EXPECT_EQ(twice.exit_code, 2);
  EXPECT_NE(twice.err.find("another-name"), std::string::npos) << twice.err;
  EXPECT_NE(twice.err.find("some-name"), std::string::npos) << twice.err;
  fs::remove_all(tree);
}

TEST_F(ZonesCommand, TableCellForARunThatCannotAnswerTheWindow) {
  const fs::path tree = run_.string() + "_tree";
  fs::create_directories(tree);
  fs::copy(run_, tree / "d1-sphere", fs::copy_options::recursive);
  const Outcome outcome = zones({"--table", tree.string(), "--min-bodies", "10"});
  EXPECT_EQ(outcome.exit_code, 0) << outcome.err;
  EXPECT_NE(outcome.out.find("| sphere | n/a [1] |"), std::string::npos) << outcome.out;
  EXPECT_NE(outcome.out.find("[1] d1-sphere: window 0.55-1.55 s is not covered"), std::string::npos)
      << outcome.out;
  EXPECT_NE(outcome.err.find("d1-sphere"), std::string::npos);
  fs::remove_all(tree);
}

}  // namespace
}  // namespace polydem
