// Postproc given damaged or inconsistent runs: a truncated frame, a run.pvd listing files that are not
// there, frames of two runs in one collection, NaN and infinity in the arrays and records it reads. Each
// must end in one clear error naming the file at fault (exit 2 from polydem-post), never a crash and never
// a table computed from the damage. The fuzz targets (fuzz/) look for the cases nobody thought of; these
// are the ones somebody will meet.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include <vtkCellArray.h>
#include <vtkDoubleArray.h>
#include <vtkFieldData.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkTypeInt64Array.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLUnstructuredGridWriter.h>

#include "polydem/output_contract.hpp"
#include "polydem_post/errors.hpp"
#include "polydem_post/particle_frame.hpp"
#include "synthetic_run.hpp"

namespace polydem {
namespace {

namespace fs = std::filesystem;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

struct PostResult {
  int exit_code = -1;
  std::string err;
};

std::string quoted(const std::string& text) {
  return "'" + text + "'";
}

PostResult discharge(const ScratchDir& scratch, const fs::path& run_dir) {
  const fs::path err = scratch.path() / "post.err";
  const std::string command = quoted(POLYDEM_POST_EXECUTABLE) + " discharge " + quoted(run_dir.string()) +
                              " >/dev/null 2>" + quoted(err.string());
  const int status = std::system(command.c_str());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, read_text(err)};
}

std::string frame_error(const fs::path& file) {
  try {
    read_particle_frame(file);
  } catch (const InputError& error) {
    return error.what();
  }
  return "";
}

// A frame written value by value (the synthetic writer cannot put NaN into x or into the field data).
struct RawFrame {
  double time = 0.0;
  double initial_mass = 2.0;
  std::vector<std::int64_t> id = {0, 1};
  std::vector<double> mass = {1.0, 1.0};
  std::vector<double> center = {0.0, 0.0, 0.5, 0.1, 0.0, 0.7};  // x y z per body
  std::vector<double> bounding_radius = {0.01, 0.01};
};

void write_raw_frame(const fs::path& file, const RawFrame& frame) {
  vtkNew<vtkUnstructuredGrid> grid;
  vtkNew<vtkPoints> points;
  vtkNew<vtkCellArray> cells;
  for (std::size_t b = 0; b < frame.id.size(); ++b) {
    const vtkIdType point = points->InsertNextPoint(0.0, 0.0, 0.0);
    cells->InsertNextCell(1, &point);
  }
  grid->SetPoints(points);
  grid->SetCells(VTK_VERTEX, cells);
  vtkNew<vtkTypeInt64Array> id;
  id->SetName(std::string(contract::kId).c_str());
  for (const std::int64_t value : frame.id) id->InsertNextValue(value);
  grid->GetPointData()->AddArray(id);
  const auto add = [](vtkFieldData* data, std::string_view name, int components,
                      const std::vector<double>& values) {
    vtkNew<vtkDoubleArray> array;
    array->SetName(std::string(name).c_str());
    array->SetNumberOfComponents(components);
    for (const double value : values) array->InsertNextValue(value);
    data->AddArray(array);
  };
  add(grid->GetPointData(), contract::kMass, 1, frame.mass);
  add(grid->GetPointData(), contract::kCenter, 3, frame.center);
  add(grid->GetPointData(), contract::kBoundingRadius, 1, frame.bounding_radius);
  add(grid->GetFieldData(), contract::kFieldTime, 1, {frame.time});
  add(grid->GetFieldData(), contract::kFieldFormatVersion, 1, {2.0});
  add(grid->GetFieldData(), contract::kFieldProbeFloorZ, 1, {0.0});
  add(grid->GetFieldData(), contract::kFieldInitialMass, 1, {frame.initial_mass});
  add(grid->GetFieldData(), contract::kFieldDischargedMass, 1, {0.0});
  add(grid->GetFieldData(), contract::kFieldGateOpenEnd, 1, {0.2});
  vtkNew<vtkXMLUnstructuredGridWriter> writer;
  writer->SetFileName(file.c_str());
  writer->SetInputData(grid);
  writer->SetDataModeToAppended();
  writer->EncodeAppendedDataOff();
  writer->SetCompressorTypeToLZ4();
  ASSERT_EQ(writer->Write(), 1);
}

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

class HostileInput : public ::testing::Test {
 protected:
  void SetUp() override { write_linear_discharge_run(run_dir(), run_); }
  fs::path run_dir() const { return scratch_.path() / "run"; }
  fs::path frame(int index) const {
    const std::string number = std::to_string(index);
    return run_dir() /
           (std::string(contract::kParticlesPrefix) + std::string(6 - number.size(), '0') + number + ".vtu");
  }
  fs::path pvd() const { return run_dir() / contract::kPvdName; }

  // The run is sound before each test damages it.
  void expect_sound() { ASSERT_EQ(discharge(scratch_, run_dir()).exit_code, 0); }

  LinearDischarge run_ = [] {
    LinearDischarge run;
    run.points_per_body = 3;  // clusters: several points per body, so the data section is long
    return run;
  }();
  ScratchDir scratch_;
};

// --- truncated frames --------------------------------------------------------------------------------

// A frame cut anywhere before the end of its data is an error naming it; cut in the closing tags after
// the data, VTK may still read it whole, and then every value must be the original one.
TEST_F(HostileInput, FrameCutAtAnyByteIsAnErrorOrTheWholeFrame) {
  expect_sound();
  const fs::path file = frame(30);
  const std::string whole = read_text(file);
  const ParticleFrame reference = read_particle_frame(file);
  const std::size_t data_end = whole.find("\n  </AppendedData>");
  ASSERT_NE(data_end, std::string::npos);
  int errors = 0;
  int cuts = 0;
  for (std::size_t cut = 0; cut < whole.size(); cut += 1 + cut / 40) {
    ++cuts;
    write_text(file, whole.substr(0, cut));
    try {
      const ParticleFrame frame = read_particle_frame(file);
      EXPECT_GE(cut, data_end) << "a frame cut at byte " << cut << " of " << whole.size() << " was accepted";
      EXPECT_EQ(frame.id, reference.id) << cut;
      EXPECT_EQ(frame.mass, reference.mass) << cut;
      EXPECT_EQ(frame.center_z, reference.center_z) << cut;
      EXPECT_EQ(frame.bounding_radius, reference.bounding_radius) << cut;
      EXPECT_EQ(frame.time, reference.time) << cut;
    } catch (const InputError& error) {
      ++errors;
      EXPECT_EQ(std::string(error.what()).rfind(file.string() + ": ", 0), 0u) << error.what();
    }
  }
  EXPECT_GT(cuts, 100);
  EXPECT_GT(errors, cuts * 9 / 10);
}

TEST_F(HostileInput, TruncatedFrameIsExitTwoNamingIt) {
  expect_sound();
  for (const double fraction : {0.1, 0.5, 0.9, 0.99}) {
    const std::string whole = read_text(frame(25));
    write_text(frame(25),
               whole.substr(0, static_cast<std::size_t>(fraction * static_cast<double>(whole.size()))));
    const PostResult result = discharge(scratch_, run_dir());
    EXPECT_EQ(result.exit_code, 2) << fraction << ": " << result.err;
    EXPECT_EQ(result.err.rfind("polydem-post discharge: " + frame(25).string() + ": ", 0), 0u) << result.err;
    EXPECT_EQ(result.err.find('\n'), result.err.size() - 1) << "one line: " << result.err;
    write_text(frame(25), whole);
  }
}

TEST_F(HostileInput, TruncatedMassCsvIsExitTwoNamingIt) {
  expect_sound();
  const fs::path csv = run_dir() / contract::kMassCsvName;
  const std::string whole = read_text(csv);
  // Cut in the middle of a row: the last row has too few fields.
  const std::size_t last_row = whole.rfind('\n', whole.size() - 2) + 1;
  write_text(csv, whole.substr(0, last_row + 6));
  const PostResult result = discharge(scratch_, run_dir());
  EXPECT_EQ(result.exit_code, 2) << result.err;
  EXPECT_NE(result.err.find(csv.string() + ":"), std::string::npos) << result.err;
}

// --- a run that did not finish ----------------------------------------------------------------------

// The run polydem-solve leaves when it is killed: run.json still "running", its process gone. The
// frames are sound; the command refuses because they end where the run stopped.
TEST_F(HostileInput, AKilledRunIsExitTwoNamingTheRunAndItsStatus) {
  expect_sound();
  SyntheticRunJson json;
  json.status = "running";
  json.simulated_time = 1.0;
  write_run_json(run_dir(), json);
  const PostResult result = discharge(scratch_, run_dir());
  EXPECT_EQ(result.exit_code, 2) << result.err;
  EXPECT_EQ(result.err, "polydem-post discharge: " + (run_dir() / "run.json").string() +
                            ": the run has not finished: status 'running' (killed or still running: run.json "
                            "names no process) at t = 1 s of 2 s; its frames end where it stopped (pass "
                            "--allow-unfinished to read them anyway)\n");
  json.status = "finished";
  write_run_json(run_dir(), json);
  expect_sound();
}

// --- a collection listing what is not there ------------------------------------------------------------

TEST_F(HostileInput, PvdListingAMissingFrameIsExitTwoNamingBoth) {
  expect_sound();
  fs::remove(frame(12));
  const PostResult result = discharge(scratch_, run_dir());
  EXPECT_EQ(result.exit_code, 2);
  EXPECT_EQ(result.err, "polydem-post discharge: " + pvd().string() +
                            ": DataSet 25 lists particles_000012.vtu, which does not exist (" +
                            frame(12).string() + ")\n");
}

TEST_F(HostileInput, PvdListingAMissingWallFrameIsExitTwo) {
  expect_sound();
  fs::remove(run_dir() / "walls_000040.vtu");
  const PostResult result = discharge(scratch_, run_dir());
  EXPECT_EQ(result.exit_code, 2);
  EXPECT_NE(result.err.find(pvd().string() + ": DataSet 82 lists walls_000040.vtu, which does not exist"),
            std::string::npos)
      << result.err;
}

// --- frames of two runs in one collection --------------------------------------------------------------

class MixedRuns : public HostileInput {
 protected:
  void SetUp() override {
    HostileInput::SetUp();
    LinearDischarge other = run_;
    other.bodies = 30;  // another fill: another initial mass (7.5 kg instead of 10 kg)
    write_linear_discharge_run(other_dir(), other);
  }
  fs::path other_dir() const { return scratch_.path() / "other"; }
};

TEST_F(MixedRuns, AFrameListedFromAnotherRunDirectoryIsRefused) {
  expect_sound();
  write_text(pvd(),
             replaced(read_text(pvd()), "\"particles_000005.vtu\"", "\"../other/particles_000005.vtu\""));
  const PostResult result = discharge(scratch_, run_dir());
  EXPECT_EQ(result.exit_code, 2);
  EXPECT_NE(result.err.find(
                pvd().string() +
                ": DataSet 11 lists '../other/particles_000005.vtu', which is not a file inside the run "
                "directory"),
            std::string::npos)
      << result.err;
}

TEST_F(MixedRuns, AFrameCopiedFromAnotherRunIsRefused) {
  expect_sound();
  fs::copy_file(other_dir() / "particles_000005.vtu", frame(5), fs::copy_options::overwrite_existing);
  const PostResult result = discharge(scratch_, run_dir());
  EXPECT_EQ(result.exit_code, 2);
  EXPECT_EQ(
      result.err,
      "polydem-post discharge: " + frame(5).string() +
          ": field data 'initial_mass' is 7.5 but 10 in the frame before; it is a run constant once the gate "
          "is open\n");
}

TEST_F(MixedRuns, TwoRunsFramesInterleavedAreRefused) {
  expect_sound();
  // The other run's frame 2 added as frame 41, listed between this run's frames 2 and 3: the numbers no
  // longer rise with time.
  fs::copy_file(other_dir() / "particles_000002.vtu", frame(41));
  write_text(pvd(), replaced(read_text(pvd()), "  </Collection>",
                             "    <DataSet timestep=\"0.125\" part=\"0\" file=\"particles_000041.vtu\"/>\n"
                             "  </Collection>"));
  const PostResult result = discharge(scratch_, run_dir());
  EXPECT_EQ(result.exit_code, 2);
  EXPECT_EQ(result.err.rfind(
                "polydem-post discharge: " + pvd().string() + ": lists particles_000003.vtu at t = 0.15", 0),
            0u)
      << result.err;
  EXPECT_NE(result.err.find("s after particles_000041.vtu at t = 0.125 s; frame numbers must rise with time"),
            std::string::npos)
      << result.err;
}

// --- NaN and infinity ------------------------------------------------------------------------------------

TEST(HostileValues, NonFiniteValueInAnyArrayTheProbeReadsNamesFileAndArray) {
  ScratchDir dir;
  const fs::path file = dir.path() / "particles_000000.vtu";
  write_raw_frame(file, RawFrame{});
  ASSERT_EQ(frame_error(file), "") << "the undamaged frame reads";
  struct Case {
    const char* what;
    void (*damage)(RawFrame&);
    std::string message;
  };
  const std::vector<Case> cases = {
      {"mass", [](RawFrame& f) { f.mass[1] = kNaN; }, "point 1: 'mass' is not finite"},
      {"center x", [](RawFrame& f) { f.center[3] = kNaN; }, "point 1: 'center' is not finite"},
      {"center y", [](RawFrame& f) { f.center[1] = -kInf; }, "point 0: 'center' is not finite"},
      {"center z", [](RawFrame& f) { f.center[5] = kInf; }, "point 1: 'center' is not finite"},
      {"bounding radius", [](RawFrame& f) { f.bounding_radius[0] = kNaN; },
       "point 0: 'bounding_radius' is not finite"},
      {"time", [](RawFrame& f) { f.time = kNaN; }, "field data 'time' is not finite"},
      {"initial mass", [](RawFrame& f) { f.initial_mass = kInf; }, "field data 'initial_mass' is not finite"},
  };
  for (const Case& c : cases) {
    RawFrame damaged;
    c.damage(damaged);
    write_raw_frame(file, damaged);
    EXPECT_EQ(frame_error(file), file.string() + ": " + c.message) << c.what;
  }
}

TEST_F(HostileInput, NaNInAFrameIsExitTwoNamingIt) {
  expect_sound();
  RawFrame damaged;
  damaged.time = 0.5;  // frame 10 of the linear discharge
  damaged.initial_mass = 10.0;
  damaged.mass[0] = kNaN;
  write_raw_frame(frame(10), damaged);
  const PostResult result = discharge(scratch_, run_dir());
  EXPECT_EQ(result.exit_code, 2);
  EXPECT_EQ(result.err,
            "polydem-post discharge: " + frame(10).string() + ": point 0: 'mass' is not finite\n");
}

TEST_F(HostileInput, NaNInMassCsvOrRunPvdIsExitTwoNamingIt) {
  expect_sound();
  const fs::path csv = run_dir() / contract::kMassCsvName;
  const std::string rows = read_text(csv);
  write_text(csv, replaced(rows, "\n0.5,", "\nnan,"));
  PostResult result = discharge(scratch_, run_dir());
  EXPECT_EQ(result.exit_code, 2);
  EXPECT_NE(result.err.find(csv.string() + ":"), std::string::npos) << result.err;
  EXPECT_NE(result.err.find("time_s 'nan' is not a finite number"), std::string::npos) << result.err;
  write_text(csv, rows);

  write_text(pvd(), replaced(read_text(pvd()), "timestep=\"0.5\"", "timestep=\"nan\""));
  result = discharge(scratch_, run_dir());
  EXPECT_EQ(result.exit_code, 2);
  EXPECT_EQ(result.err, "polydem-post discharge: " + pvd().string() +
                            ": DataSet 21: timestep 'nan' is not a finite number\n");
}

}  // namespace
}  // namespace polydem
