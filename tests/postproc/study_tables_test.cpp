// Tables 4-6 on synthetic results trees whose answers are known: steady discharges at body_mass /
// frame_dt kg/s (LinearDischarge), so every rate, residual and deviation is exact; and every way a tree
// can be unfit for the tables (a design without its sphere run, a run still running or stopped early, a
// window past the end of the frames, frames that disagree with mass.csv, two runs in one place, runs from
// two binaries) is reported naming the run.
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include "polydem/output_contract.hpp"
#include "polydem_post/errors.hpp"
#include "polydem_post/study_results.hpp"
#include "polydem_post/study_tables.hpp"
#include "study_tree.hpp"
#include "synthetic_run.hpp"

namespace polydem {
namespace {

TableOptions options() {
  return synthetic_table_options();
}

class StudyTablesTest : public ::testing::Test {
 protected:
  void add(const TreeRun& run) { write_tree_run(scratch_.path(), run); }
  StudyTables analyse(const TableOptions& o = options()) {
    results_ = find_study_runs(scratch_.path());
    return analyse_study(results_, o);
  }
  const RunResult& result(const StudyTables& t, const std::string& name) {
    for (const RunResult& r : t.runs)
      if (r.run->name == name) return r;
    throw std::runtime_error("no result for " + name);
  }
  ScratchDir scratch_;
  StudyResults results_;
};

TEST_F(StudyTablesTest, KnownResidualsRatesAndDeviations) {
  add({.name = "d1-sphere"});
  add({.name = "d1-ps3", .shape = "ps3", .bodies = 50});  // 12.5 kg, 14 bodies (3.5 kg) left: 28 %
  add({.name = "d1-ps3-cp1", .shape = "ps3", .contact_points = "1", .bodies = 44});  // 11 kg, 2 kg: 18.18 %
  add({.name = "d3-sphere", .design = 3});                                           // 5 kg/s
  add({.name = "d3-cls1", .design = 3, .shape = "cls1", .body_mass = 0.2});          // 4 kg/s: -20 %
  add({.name = "d5-sphere", .design = 5});                                           // 5 kg/s over 0.5 s
  add({.name = "d5-ps1", .design = 5, .shape = "ps1", .body_mass = 0.125});  // 2.5 kg/s over 1 s: -50 %
  const StudyTables t = analyse();
  ASSERT_TRUE(t.ok()) << (t.input_problems.empty() ? t.disagreements.front() : t.input_problems.front());
  EXPECT_NEAR(result(t, "d1-sphere").residual_percent(), 10.0, 1e-12);
  EXPECT_EQ(result(t, "d1-sphere").residual_time, 2.0);
  EXPECT_NEAR(result(t, "d1-ps3").residual_percent(), 28.0, 1e-12);
  EXPECT_NEAR(result(t, "d1-ps3-cp1").residual_percent(), 200.0 / 11.0, 1e-12);
  EXPECT_NEAR(result(t, "d3-sphere").rate(), 5.0, 1e-12);
  EXPECT_NEAR(result(t, "d3-cls1").rate(), 4.0, 1e-12);
  EXPECT_NEAR(result(t, "d3-cls1").fit->r_squared, 1.0, 1e-12);
  EXPECT_EQ(result(t, "d5-sphere").window->length, 0.5)
      << "spheres and clusters in design 5: the short window";
  EXPECT_EQ(result(t, "d5-ps1").window->length, 1.0);
  EXPECT_EQ(result(t, "d3-sphere").window->start, 0.2) << "from the full opening";
  // One body per 0.05 s: 2 bodies in every 0.1 s bin, a perfectly steady discharge.
  ASSERT_TRUE(result(t, "d3-sphere").steadiness.has_value()) << result(t, "d3-sphere").steadiness_problem;
  EXPECT_EQ(result(t, "d3-sphere").steadiness->bins, 10u);
  EXPECT_NEAR(result(t, "d3-sphere").steadiness->allan_relative, 0.0, 1e-9);
  EXPECT_NEAR(result(t, "d3-sphere").steadiness->counting_level(), 1.0 / std::sqrt(2.0), 1e-12);
  EXPECT_EQ(result(t, "d5-sphere").steadiness->bins, 5u) << "over the short window";

  const std::string md = tables_markdown(t, options());
  EXPECT_NE(md.find("| shape | design 1 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| sphere | 10 % (2 s) |"), std::string::npos) << md;
  EXPECT_NE(md.find("| PS3 | 28 % (2 s) |"), std::string::npos) << md;
  EXPECT_NE(md.find("| PS3 (#1) | 18.2 % (2 s) |"), std::string::npos) << md;
  EXPECT_NE(md.find("| sphere | 5 kg/s (r² 1) |"), std::string::npos) << md;
  EXPECT_NE(md.find("| CLS1 | -20 % (4 kg/s, r² 1) |"), std::string::npos) << md;
  EXPECT_NE(md.find("| PS1 | -50 % (2.5 kg/s, r² 1) |"), std::string::npos) << md;
  EXPECT_EQ(md.find("(no runs of designs"), std::string::npos) << "no table is empty here" << md;
  EXPECT_NE(md.find("| shape | design 1 | design 3 | design 5 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| CLS1 | — | 0.000 (counting 0.707) | — |"), std::string::npos) << md;

  const std::vector<TextFile> csv = tables_csv(t);
  ASSERT_EQ(csv.size(), 5u);
  EXPECT_EQ(csv[0].name, "table4.csv");
  EXPECT_EQ(csv[0].text,
            "shape,design1_residual_percent,design1_residual_time_s,design1_stop_reason\n"
            "sphere,10,2,end_time\nPS3,28,2,end_time\nPS3 (#1),18.181818181818183,2,end_time\n");
  EXPECT_EQ(csv[1].text.substr(0, csv[1].text.find('\n')),
            "shape,design3_deviation_percent,design3_rate_kg_per_s,design3_r_squared,design3_window_start_s,"
            "design3_window_length_s");
  // CSV numbers read back exactly, so they carry the fit's rounding: compare them as numbers.
  const auto expect_row = [](const std::string& text, const std::string& label,
                             const std::vector<double>& values) {
    const auto at = text.find("\n" + label + ",");
    ASSERT_NE(at, std::string::npos) << label << " in " << text;
    std::istringstream row(
        text.substr(at + label.size() + 2, text.find('\n', at + 1) - at - label.size() - 2));
    std::string cell;
    for (const double expected : values) {
      ASSERT_TRUE(std::getline(row, cell, ',')) << label;
      if (std::isnan(expected)) {
        EXPECT_EQ(cell, "") << label;
      } else {
        EXPECT_NEAR(std::stod(cell), expected, 1e-9 * std::max(1.0, std::abs(expected))) << label;
      }
    }
  };
  const double none = std::nan("");
  expect_row(csv[1].text, "sphere", {none, 5.0, 1.0, 0.2, 1.0});
  expect_row(csv[1].text, "CLS1", {-20.0, 4.0, 1.0, 0.2, 1.0});
  expect_row(csv[2].text, "sphere", {none, 5.0, 1.0, 0.2, 0.5});
  expect_row(csv[2].text, "PS1", {-50.0, 2.5, 1.0, 0.2, 1.0});
  EXPECT_EQ(csv[3].name, "steadiness.csv");
  expect_row(csv[3].text, "PS1",
             {none, none, none, none, none, none, none, none, none, none, none, none, 0.0,
              1.0 / std::sqrt(2.0), 10.0, 0.1, 0.2, 1.0});
  EXPECT_EQ(csv[4].name, "runs.csv");
  EXPECT_NE(csv[4].text.find("\nd1-ps3-cp1,1,ps3,1,finished,end_time,2,11,2,2,"), std::string::npos)
      << csv[4].text;
}

TEST_F(StudyTablesTest, AFlowStopOrAnEmptyHopperBeforeTheHorizonGivesTheResidualThere) {
  add({.name = "d2-cls2", .design = 2, .shape = "cls2", .frame_count = 31, .stop_reason = "flow_stopped"});
  const StudyTables t = analyse();
  ASSERT_TRUE(t.ok()) << t.input_problems.front();
  EXPECT_EQ(result(t, "d2-cls2").residual_time, 1.5);
  EXPECT_NEAR(result(t, "d2-cls2").residual_percent(), 35.0, 1e-12);  // 14 of 40 bodies left
  EXPECT_NE(tables_markdown(t, options()).find("| CLS2 | 35 % (flow stopped at 1.5 s) |"), std::string::npos);
}

TEST_F(StudyTablesTest, EveryProblemNamesTheRun) {
  add({.name = "d1-sphere"});
  add({.name = "d1-cls1", .shape = "cls1", .status = "running"});
  add({.name = "d2-sphere", .design = 2, .frame_count = 31});  // end_time at 1.5 s < the 2 s horizon
  add({.name = "d3-sphere",
       .design = 3,
       .frame_count = 21,
       .stop_reason = "hopper_empty"});                  // frames end at 1 s
  add({.name = "d4-ps2", .design = 4, .shape = "ps2"});  // no sphere run in design 4
  const StudyTables t = analyse();
  ASSERT_EQ(t.input_problems.size(), 4u);
  auto has = [&](const std::string& a, const std::string& b) {
    for (const std::string& p : t.input_problems)
      if (p.find(a) != std::string::npos && p.find(b) != std::string::npos) return true;
    return false;
  };
  EXPECT_TRUE(has("d1-cls1 (design 1, CLS1)", "status 'running'"));
  EXPECT_TRUE(has("d2-sphere (design 2, sphere)",
                  "stopped at t = 1.5 s (its time.end_time), before the Table 4 time"));
  EXPECT_TRUE(
      has("d3-sphere (design 3, sphere)", "the fit window 0.2-1.2 s reaches outside the frames (0-1 s)"));
  EXPECT_TRUE(has("design 4: no sphere run to compare with", "d4-ps2"));
  EXPECT_TRUE(t.disagreements.empty());
}

// Four spheres leave by t = 0.4 s: a window from 0.7 s sees a constant (empty) hopper, no reference rate.
TEST_F(StudyTablesTest, ASphereRunWithoutDischargeInItsWindowIsNoReference) {
  add({.name = "d3-sphere", .design = 3, .bodies = 4});
  add({.name = "d3-ps1", .design = 3, .shape = "ps1"});
  TableOptions o = options();
  o.window_offset = 0.5;
  const StudyTables t = analyse(o);
  ASSERT_EQ(t.input_problems.size(), 1u);
  EXPECT_EQ(
      t.input_problems[0].rfind("d3-sphere (design 3, sphere): no discharge in its rate window 0.7-1.7 s", 0),
      0u)
      << t.input_problems[0];
  EXPECT_NE(t.input_problems[0].find("--window-offset"), std::string::npos);
  EXPECT_TRUE(analyse().ok()) << "the default window holds the four discharges";
}

TEST_F(StudyTablesTest, FramesThatDisagreeWithMassCsvAreADisagreementNamingTheRun) {
  add({.name = "d1-sphere"});
  const std::filesystem::path csv = scratch_.path() / "d1-sphere" / contract::kMassCsvName;
  std::string text = read_text(csv);
  const auto at = text.find("\n1,6,4,");  // t = 1 s: 6 kg in the hopper, 4 kg discharged
  ASSERT_NE(at, std::string::npos) << text;
  text.replace(at, 7, "\n1,5.5,4.5,");
  write_text(csv, text);
  const StudyTables t = analyse();
  EXPECT_TRUE(t.input_problems.empty()) << t.input_problems.front();
  ASSERT_EQ(t.disagreements.size(), 1u);
  EXPECT_EQ(t.disagreements[0].rfind("d1-sphere (design 1, sphere): frames and mass.csv disagree", 0), 0u)
      << t.disagreements[0];
}

TEST_F(StudyTablesTest, RunsFromTwoBinariesAreNotOneStudy) {
  add({.name = "d1-sphere"});
  add({.name = "d1-cls3", .shape = "cls3", .binary_hash = "00000000000000bb"});
  const StudyTables t = analyse();
  ASSERT_EQ(t.input_problems.size(), 1u);
  EXPECT_NE(t.input_problems[0].find("2 different polydem-solve binaries (00000000000000aa: d1-sphere; "
                                     "00000000000000bb: d1-cls3)"),
            std::string::npos)
      << t.input_problems[0];
  TableOptions o = options();
  o.allow_mixed_binaries = true;
  EXPECT_TRUE(analyse(o).ok());
}

TEST_F(StudyTablesTest, TwoRunsInOnePlaceOrNoRunAtAllIsAnError) {
  EXPECT_THROW(find_study_runs(scratch_.path()), InputError);
  add({.name = "a"});
  add({.name = "b"});
  try {
    find_study_runs(scratch_.path());
    FAIL() << "two design-1 sphere runs";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("is design 1, sphere again"), std::string::npos) << e.what();
  }
  // The directory name does not decide: "a" and "b" are told apart by their run.json only.
  add({.name = "b", .shape = "ps1"});
  const StudyResults results = find_study_runs(scratch_.path());
  ASSERT_EQ(results.runs.size(), 2u);
  EXPECT_EQ(results.runs[1].label(), "PS1");
}

}  // namespace
}  // namespace polydem
