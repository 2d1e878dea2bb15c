// Archived runs (archived_run.hpp): a run kept without its frames and mass.csv gives the tables the same
// numbers as the run itself; the archive refuses what it cannot vouch for, and a damaged archive is an
// error naming the file (and line).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <string>

#include <sys/wait.h>

#include <nlohmann/json.hpp>

#include "polydem/output_contract.hpp"
#include "polydem_post/archived_run.hpp"
#include "polydem_post/errors.hpp"
#include "polydem_post/study_results.hpp"
#include "polydem_post/study_tables.hpp"
#include "study_tree.hpp"
#include "synthetic_run.hpp"
#include "zone_run_writer.hpp"

namespace polydem {
namespace {

namespace fs = std::filesystem;

// A steady discharge of `bodies` bodies, one per 0.05 s frame from the full opening at 0.2 s
// (study_tree.hpp).
void add_run(const fs::path& root, const std::string& name, int design, const std::string& shape, int bodies,
             const std::string& status = "finished") {
  write_tree_run(root, {.name = name, .design = design, .shape = shape, .bodies = bodies, .status = status});
}

TableOptions options() {
  return synthetic_table_options();
}

std::string without_archive_note(const std::string& md) {
  const auto at = md.find(" runs are archived");
  if (at == std::string::npos) return md;
  return md.substr(0, md.rfind('\n', at) + 1);
}

TEST(ArchivedRun, ATreeOfArchivesGivesTheTablesOfItsRuns) {
  ScratchDir live, kept;
  add_run(live.path(), "d1-sphere", 1, "sphere", 40);
  add_run(live.path(), "d1-ps3", 1, "ps3", 50);
  add_run(live.path(), "d5-sphere", 5, "sphere", 40);
  add_run(live.path(), "d5-cls2", 5, "cls2", 36);
  for (const char* name : {"d1-sphere", "d1-ps3", "d5-sphere", "d5-cls2"}) {
    const MassCsvCheck check = archive_run(live.path() / name, kept.path() / name, 1e-9);
    EXPECT_TRUE(check.agrees()) << name;
    EXPECT_TRUE(is_archived_run(kept.path() / name)) << name;
    EXPECT_FALSE(fs::exists(kept.path() / name / contract::kPvdName)) << name;
    EXPECT_FALSE(fs::exists(kept.path() / name / contract::kMassCsvName)) << name;
  }
  const StudyResults live_runs = find_study_runs(live.path()), kept_runs = find_study_runs(kept.path());
  const StudyTables from_frames = analyse_study(live_runs, options());
  const StudyTables from_archive = analyse_study(kept_runs, options());
  ASSERT_TRUE(from_frames.ok());
  ASSERT_TRUE(from_archive.ok()) << (from_archive.input_problems.empty() ? ""
                                                                         : from_archive.input_problems[0]);
  ASSERT_EQ(from_frames.runs.size(), from_archive.runs.size());
  for (std::size_t k = 0; k < from_frames.runs.size(); ++k) {
    const RunResult &a = from_frames.runs[k], &b = from_archive.runs[k];
    EXPECT_FALSE(a.archived);
    EXPECT_TRUE(b.archived);
    EXPECT_EQ(a.frames, b.frames);
    EXPECT_EQ(a.initial_mass, b.initial_mass);
    EXPECT_EQ(a.residual_time, b.residual_time);
    EXPECT_EQ(a.residual_mass, b.residual_mass);
    ASSERT_TRUE(a.fit && b.fit);
    EXPECT_EQ(a.rate(), b.rate());
    EXPECT_EQ(a.fit->r_squared, b.fit->r_squared);
    EXPECT_EQ(a.check.max_abs_dm, b.check.max_abs_dm);
    ASSERT_EQ(a.steadiness.has_value(), b.steadiness.has_value())
        << a.steadiness_problem << b.steadiness_problem;
    if (a.steadiness) {
      EXPECT_EQ(a.steadiness->bins, b.steadiness->bins);
      EXPECT_EQ(a.steadiness->allan_relative, b.steadiness->allan_relative);
      EXPECT_EQ(a.steadiness->mean_bin_bodies, b.steadiness->mean_bin_bodies);
    }
  }
  const auto csv_a = tables_csv(from_frames), csv_b = tables_csv(from_archive);
  ASSERT_EQ(csv_a.size(), csv_b.size());
  for (std::size_t k = 0; k < csv_a.size(); ++k) EXPECT_EQ(csv_a[k].text, csv_b[k].text) << csv_a[k].name;
  const std::string md = tables_markdown(from_archive, options());
  EXPECT_NE(md.find("4 of the 4 runs are archived"), std::string::npos) << md;
  EXPECT_EQ(without_archive_note(md), tables_markdown(from_frames, options()));
}

TEST(ArchivedRun, TheArchiveRefusesWhatItCannotVouchFor) {
  ScratchDir scratch;
  add_run(scratch.path(), "running", 1, "sphere", 40, "running");
  EXPECT_THROW(archive_run(scratch.path() / "running", scratch.path() / "out1", 1e-9), InputError);
  EXPECT_FALSE(fs::exists(scratch.path() / "out1" / contract::kRunJsonName));

  add_run(scratch.path(), "run", 1, "sphere", 40);
  archive_run(scratch.path() / "run", scratch.path() / "out2", 1e-9);
  try {
    archive_run(scratch.path() / "run", scratch.path() / "out2", 1e-9);  // it holds a run now
    FAIL() << "no error";
  } catch (const RequestError& error) {
    EXPECT_NE(std::string(error.what()).find("already holds a run"), std::string::npos) << error.what();
  }

  // mass.csv says otherwise at one frame: not archived, nothing written.
  const fs::path mass = scratch.path() / "run" / contract::kMassCsvName;
  std::string text = read_text(mass);
  const auto row = text.find("\n1,");
  ASSERT_NE(row, std::string::npos) << text;
  text.replace(row + 3, 1, "9");  // the mass at t = 1 s
  write_text(mass, text);
  try {
    archive_run(scratch.path() / "run", scratch.path() / "out3", 1e-9);
    FAIL() << "no error";
  } catch (const RequestError& error) {
    EXPECT_NE(std::string(error.what()).find("disagree"), std::string::npos) << error.what();
  }
  EXPECT_FALSE(fs::exists(scratch.path() / "out3" / contract::kRunJsonName));
}

TEST(ArchivedRun, ADamagedArchiveIsAnErrorNamingItsFile) {
  ScratchDir scratch;
  add_run(scratch.path(), "live", 1, "sphere", 40);
  const fs::path dir = scratch.path() / "kept";
  archive_run(scratch.path() / "live", dir, 1e-9);
  const RunInfo info = read_run_info(dir);
  const fs::path series = dir / kHopperMassCsvName, json = dir / kArchiveJsonName;
  const std::string good_series = read_text(series), good_json = read_text(json);
  const auto expect_error = [&](const std::string& where, const std::string& what) {
    try {
      read_archived_run(info);
      FAIL() << "no error for " << what;
    } catch (const InputError& error) {
      EXPECT_NE(std::string(error.what()).find(where), std::string::npos) << error.what();
      EXPECT_NE(std::string(error.what()).find(what), std::string::npos) << error.what();
    }
  };
  EXPECT_NO_THROW(read_archived_run(info));

  std::string text = good_series;
  text.replace(text.find('\n', text.find('\n') + 1) + 1, 1, "x");  // line 3's time
  write_text(series, text);
  expect_error(series.string() + ":3:", "is not a finite number");
  // The same field messages as mass.csv's (csv_rows.hpp).
  write_text(series, "time_s,mass_in_hopper_kg,bodies_in_hopper\n0,-1,2\n");
  expect_error(series.string() + ":2:", "mass_in_hopper_kg '-1' is negative");
  write_text(series, "time_s,mass_in_hopper_kg,bodies_in_hopper\n0,1,2.5\n");
  expect_error(series.string() + ":2:", "bodies_in_hopper '2.5' is not an integer");
  write_text(series, "time_s,mass_kg\n0,1,2\n");
  expect_error(series.string() + ":1:", "expected 'time_s,mass_in_hopper_kg,bodies_in_hopper'");
  write_text(series, "time_s,mass_in_hopper_kg,bodies_in_hopper\n0,1,2\n0,1,2\n");
  expect_error(series.string() + ":3:", "does not follow");
  write_text(series, good_series);

  nlohmann::json j = nlohmann::json::parse(good_json);
  j["archive_version"] = 2;
  write_text(json, j.dump());
  expect_error(json.string(), "archive_version is not 1");
  j = nlohmann::json::parse(good_json);
  j["check"]["frames"] = 7;
  write_text(json, j.dump());
  expect_error(json.string(), "check.frames is 7");
  j = nlohmann::json::parse(good_json);
  j["check"]["unmatched_frames"] = -1;
  write_text(json, j.dump());
  expect_error(json.string(), "'unmatched_frames' is not a count");
  j = nlohmann::json::parse(good_json);
  j["check"]["frames"] = 1e300;
  write_text(json, j.dump());
  expect_error(json.string(), "'frames' is not a count");
  j = nlohmann::json::parse(good_json);
  j["check"].erase("max_abs_dm_kg");
  write_text(json, j.dump());
  expect_error(json.string(), "'max_abs_dm_kg' is missing");
  write_text(json, "{");
  expect_error(json.string(), "not JSON");
}

// An archive.json beside frames does not make a live run an archive: its frames are read.
TEST(ArchivedRun, ALiveRunIsReadFromItsFramesEvenBesideAnArchive) {
  ScratchDir scratch;
  add_run(scratch.path(), "run", 1, "sphere", 40);
  write_text(scratch.path() / "run" / kArchiveJsonName, "{}");
  EXPECT_FALSE(is_archived_run(scratch.path() / "run"));
  const HopperSeries series = read_run_series(scratch.path() / "run", read_run_info(scratch.path() / "run"));
  EXPECT_FALSE(series.file.empty());  // read from the frame files
}

// The command on a run with the frames a solver writes (centres, velocities: zone_run_writer.hpp), so that
// it also measures the zones and heap rows it keeps.
TEST(ArchivedRun, TheCommandArchivesAndRefusesAnOccupiedDirectory) {
  ScratchDir scratch;
  const fs::path run_dir = scratch.path() / "run";
  fs::create_directories(run_dir);
  std::vector<test::DiskBody> bodies;  // 200 bodies at rest on a lattice in the flat hopper
  for (int k = 0; k < 200; ++k) {
    test::DiskBody b;
    b.id = k;
    b.center = {-0.18 + 0.02 * (k % 19), -0.08 + 0.02 * ((k / 19) % 9), 0.01 + 0.02 * (k / 171)};
    bodies.push_back(b);
  }
  test::write_disk_frames(run_dir, 5, bodies, 0.05);
  test::DiskRunJson json;
  json.gate_open_end = 0.05;
  test::write_disk_run_json(run_dir, json);
  std::vector<MassCsvRow> rows;
  for (int f = 0; f < 5; ++f) rows.push_back({0.05 * f, 200 * 0.01, 0.0, 200, 0});
  write_mass_csv(run_dir, rows);

  const auto run = [&](const std::string& arguments) {
    const std::string command = "'" + std::string(POLYDEM_POST_EXECUTABLE) + "' archive " + arguments +
                                " >'" + (scratch.path() / "out.txt").string() + "' 2>'" +
                                (scratch.path() / "err.txt").string() + "'";
    const int status = std::system(command.c_str());
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  };
  const fs::path kept = scratch.path() / "kept";
  const std::string dirs = "'" + run_dir.string() + "' '" + kept.string() + "'";
  ASSERT_EQ(run(dirs), 0) << read_text(scratch.path() / "err.txt");
  EXPECT_EQ(read_text(scratch.path() / "out.txt").rfind("archive result: ", 0), 0u);
  EXPECT_NE(read_text(scratch.path() / "out.txt").find("5 frames"), std::string::npos);
  const nlohmann::json archive = nlohmann::json::parse(read_text(kept / kArchiveJsonName));
  EXPECT_EQ(archive.at("check").at("frames"), 5);
  EXPECT_TRUE(archive.at("zones").contains("options"));
  EXPECT_EQ(archive.at("heap").at("bodies_in_hopper"), 200);
  EXPECT_EQ(read_text(kept / contract::kRunJsonName), read_text(run_dir / contract::kRunJsonName));

  EXPECT_EQ(run(dirs), 2);
  EXPECT_NE(read_text(scratch.path() / "err.txt").find("already holds a run"), std::string::npos);
  EXPECT_EQ(run("'" + run_dir.string() + "'"), 2);  // no OUT_DIR
  EXPECT_NE(read_text(scratch.path() / "err.txt").find("give RUN_DIR and OUT_DIR"), std::string::npos);
}

}  // namespace
}  // namespace polydem
