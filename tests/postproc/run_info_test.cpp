// run.json read back: the fields the study needs, typed; the hand-written format before
// run_json_version (scene values as strings) still reads; every defect names the file.
#include <gtest/gtest.h>

#include "polydem/output_contract.hpp"
#include "polydem_post/errors.hpp"
#include "polydem_post/run_info.hpp"
#include "synthetic_run.hpp"

namespace polydem {
namespace {

std::string error_of(const std::filesystem::path& run_dir) {
  try {
    read_run_info(run_dir);
  } catch (const InputError& error) {
    return error.what();
  }
  return "";
}

TEST(RunInfo, ReadsTheFieldsOfAFinishedRun) {
  ScratchDir dir;
  SyntheticRunJson run;
  run.design = 4;
  run.shape = "ps2";
  run.contact_points = "1";
  run.stop_reason = "flow_stopped";
  run.simulated_time = 7.25;
  run.end_time = 20.0;
  write_run_json(dir.path(), run);
  const RunInfo info = read_run_info(dir.path());
  EXPECT_EQ(info.version, 2);
  EXPECT_TRUE(info.finished());
  EXPECT_EQ(info.stop_reason, "flow_stopped");
  EXPECT_EQ(info.simulated_time, 7.25);
  EXPECT_EQ(info.end_time, 20.0);
  EXPECT_EQ(info.design, 4);
  EXPECT_EQ(info.shape, "ps2");
  EXPECT_EQ(info.contact_points, "1");
  EXPECT_EQ(info.gate_open_start, 0.1);
  EXPECT_EQ(info.gate_open_end, 0.2);
  EXPECT_EQ(info.initial_mass, 10.0);
  EXPECT_EQ(info.binary_hash, "00000000000000aa");
  EXPECT_EQ(info.input_hash, "0123456789abcdef");
  EXPECT_EQ(info.wall_seconds, 12.5);
  EXPECT_EQ(info.threads, 1);
  EXPECT_EQ(info.scene_number("hopper.gate_open_end"), 0.2);
  EXPECT_EQ(info.scene_text("hopper.design"), "4");
}

TEST(RunInfo, ARunningRunHasNoStopReason) {
  ScratchDir dir;
  SyntheticRunJson run;
  run.status = "running";
  write_run_json(dir.path(), run);
  const RunInfo info = read_run_info(dir.path());
  EXPECT_FALSE(info.finished());
  EXPECT_EQ(info.stop_reason, "");
}

TEST(RunInfo, ReadsTheFormatBeforeVersionTwo) {
  ScratchDir dir;
  write_text(
      dir.path() / contract::kRunJsonName,
      "{\n  \"polydem_version\": \"0.1.0\",\n  \"status\": \"finished\",\n  \"threads\": 2,\n"
      "  \"simulated_time_s\": 4,\n  \"wall_seconds\": 51.5,\n  \"initial_mass_kg\": 15.0003,\n"
      "  \"scene\": {\"time.end_time\": \"4.0\", \"hopper.design\": \"1\", \"particles.shape\": \"sphere\",\n"
      "    \"polyhedra.contact_points\": \"2\", \"hopper.gate_open_start\": \"1.0\",\n"
      "    \"hopper.gate_open_end\": \"1.2\"}\n}\n");
  const RunInfo info = read_run_info(dir.path());
  EXPECT_EQ(info.version, 1);
  EXPECT_EQ(info.end_time, 4.0);
  EXPECT_EQ(info.design, 1);
  EXPECT_EQ(info.gate_open_end, 1.2);
  EXPECT_EQ(info.stop_reason, "");
}

TEST(RunInfo, DefectsNameTheFile) {
  ScratchDir dir;
  const std::string file = (dir.path() / contract::kRunJsonName).string();
  EXPECT_EQ(error_of(dir.path()).rfind(file + ": missing", 0), 0u);
  write_text(file, "{\"status\": \"finished\",");
  EXPECT_EQ(error_of(dir.path()).rfind(file + ": not valid JSON", 0), 0u) << error_of(dir.path());
  write_text(file, "[1, 2]");
  EXPECT_EQ(error_of(dir.path()), file + ": is not a JSON object");
  SyntheticRunJson run;
  write_run_json(dir.path(), run);
  std::string text = read_text(file);
  const auto replace = [&](const std::string& from, const std::string& to) {
    std::string out = text;
    const auto at = out.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    out.replace(at, from.size(), to);
    write_text(file, out);
  };
  replace("\"hopper.design\": 1", "\"hopper.desgn\": 1");
  EXPECT_EQ(error_of(dir.path()), file + ": lacks 'hopper.design'");
  replace("\"hopper.design\": 1", "\"hopper.design\": null");
  EXPECT_EQ(error_of(dir.path()), file + ": scene value 'hopper.design' is null, expected a number");
  replace("\"status\": \"finished\"", "\"status\": 3");
  EXPECT_EQ(error_of(dir.path()), file + ": 'status' is number, expected a string");
  replace("\"hopper.gate_open_end\": ", "\"hopper.gate_open_end\": \"soon\", \"was\": ");
  EXPECT_EQ(error_of(dir.path()), file + ": scene value 'hopper.gate_open_end' is 'soon', expected a number");
}

}  // namespace
}  // namespace polydem
