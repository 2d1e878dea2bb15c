// polydem-post tables and plot run as a user runs them, on synthetic results trees: the exit codes of
// the project's convention (0, 2 for what is missing, 3 for frames that disagree with mass.csv), the
// files written with --out (and none when a run is missing something), and charts that are real PNGs
// with a curve of each shape's colour on them.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <string>

#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPNGReader.h>
#include <vtkPointData.h>
#include <vtkUnsignedCharArray.h>

#include "polydem/output_contract.hpp"
#include "study_tree.hpp"
#include "synthetic_run.hpp"

namespace polydem {
namespace {

namespace fs = std::filesystem;

struct CliResult {
  int exit_code = -1;
  std::string out, err;
};

CliResult run_post(const ScratchDir& scratch, const std::string& arguments) {
  const fs::path out = scratch.path() / "cli.out", err = scratch.path() / "cli.err";
  const std::string command = "'" + std::string(POLYDEM_POST_EXECUTABLE) + "' " + arguments + " >'" +
                              out.string() + "' 2>'" + err.string() + "'";
  const int status = std::system(command.c_str());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, read_text(out), read_text(err)};
}

// A run of `design` and `shape` discharging one body of `body_mass` kg per 0.05 s frame (study_tree.hpp).
void add_run(const fs::path& root, const std::string& name, int design, const std::string& shape,
             double body_mass = 0.25) {
  write_tree_run(root, {.name = name, .design = design, .shape = shape, .body_mass = body_mass});
}

class StudyCli : public ::testing::Test {
 protected:
  void SetUp() override {
    fs::create_directories(tree());
    add_run(tree(), "d1-sphere", 1, "sphere");
    add_run(tree(), "d1-cls1", 1, "cls1");
    add_run(tree(), "d3-sphere", 3, "sphere");
    add_run(tree(), "d3-ps2", 3, "ps2", 0.2);
  }
  fs::path tree() const { return scratch_.path() / "results"; }
  std::string quoted(const fs::path& p) const { return "'" + p.string() + "'"; }
  // The synthetic runs last 2 s: the Table 4 time and the windows must fit.
  std::string fitting() const { return " --horizon 2 --window-length 1 --short-window-length 0.5"; }
  ScratchDir scratch_;
};

TEST_F(StudyCli, TablesPrintMarkdownAndWriteCsv) {
  const fs::path out = scratch_.path() / "tables";
  const CliResult r = run_post(scratch_, "tables " + quoted(tree()) + fitting() + " --out " + quoted(out));
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  EXPECT_NE(r.out.find("## Table 4"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("| PS2 | -20 % (4 kg/s, r² 1) |"), std::string::npos) << r.out;
  for (const char* file : {"tables.md", "table4.csv", "table5.csv", "table6.csv", "runs.csv"})
    EXPECT_TRUE(fs::exists(out / file)) << file;
  EXPECT_EQ(read_text(out / "tables.md"), r.out);
}

TEST_F(StudyCli, AMissingSphereRunIsExitTwoAndWritesNothing) {
  fs::remove_all(tree() / "d3-sphere");
  const fs::path out = scratch_.path() / "tables";
  const CliResult r = run_post(scratch_, "tables " + quoted(tree()) + fitting() + " --out " + quoted(out));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err,
            "polydem-post tables: design 3: no sphere run to compare with (runs of design 3: d3-ps2)\n");
  EXPECT_FALSE(fs::exists(out));
  // A window longer than the runs names each run it does not fit.
  const CliResult w = run_post(scratch_, "tables " + quoted(tree()) + " --horizon 2 --window-length 5");
  EXPECT_EQ(w.exit_code, 2);
  EXPECT_NE(w.err.find("d3-ps2 (design 3, PS2): the fit window 0.2-5.2 s reaches outside the frames"),
            std::string::npos)
      << w.err;
  // A run that is not there at all.
  EXPECT_EQ(run_post(scratch_, "tables " + quoted(scratch_.path() / "nowhere")).exit_code, 2);
}

TEST_F(StudyCli, FramesThatDisagreeWithMassCsvAreExitThree) {
  const fs::path csv = tree() / "d1-cls1" / contract::kMassCsvName;
  std::string text = read_text(csv);
  const auto at = text.find("\n1,6,4,");
  ASSERT_NE(at, std::string::npos);
  text.replace(at, 7, "\n1,5.5,4.5,");
  write_text(csv, text);
  const CliResult r = run_post(scratch_, "tables " + quoted(tree()) + fitting());
  EXPECT_EQ(r.exit_code, 3) << r.err;
  EXPECT_EQ(r.err.rfind("polydem-post tables: d1-cls1 (design 1, CLS1): frames and mass.csv disagree", 0), 0u)
      << r.err;
  EXPECT_NE(r.out.find("## Table 4"), std::string::npos) << "the tables are still printed";
}

bool can_render() {
  const char* display = std::getenv("DISPLAY");
  return std::system("command -v xvfb-run > /dev/null 2>&1") == 0 || (display != nullptr && *display != '\0');
}

// How many pixels of the image have this colour (within a few units, for antialiasing).
int pixels_of(vtkImageData* image, int r, int g, int b) {
  vtkUnsignedCharArray* rgb = vtkUnsignedCharArray::SafeDownCast(image->GetPointData()->GetScalars());
  int count = 0;
  for (vtkIdType k = 0; k < rgb->GetNumberOfTuples(); ++k) {
    const int dr = rgb->GetComponent(k, 0) - r, dg = rgb->GetComponent(k, 1) - g,
              db = rgb->GetComponent(k, 2) - b;
    if (dr * dr + dg * dg + db * db < 300) ++count;
  }
  return count;
}

TEST_F(StudyCli, PlotDrawsOneChartPerDesignWithEveryShape) {
  if (!can_render()) GTEST_SKIP() << "no X display and no xvfb-run (apt-get install xvfb)";
  const fs::path out = scratch_.path() / "plots";
  const CliResult r = run_post(
      scratch_, "plot " + quoted(tree()) + fitting() + " --out " + quoted(out) + " --width 640 --height 480");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("mass_design1.png"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(out / "approaches_design1.png")) << "no approach #1 run, no comparison chart";
  for (const char* name : {"mass_design1.png", "mass_design3.png"}) {
    vtkNew<vtkPNGReader> reader;
    reader->SetFileName((out / name).c_str());
    reader->Update();
    vtkImageData* image = reader->GetOutput();
    int dims[3];
    image->GetDimensions(dims);
    EXPECT_EQ(dims[0], 640) << name;
    EXPECT_EQ(dims[1], 480) << name;
    EXPECT_GT(pixels_of(image, 255, 255, 255), 640 * 480 / 2) << name << ": a white background";
    // Spheres are drawn black, CLS1 orange (230, 159, 0) and PS2 blue (0, 114, 178): lines of a few
    // hundred pixels each.
    EXPECT_GT(pixels_of(image, 0, 0, 0), 300) << name;
    if (std::string(name) == "mass_design1.png") {
      EXPECT_GT(pixels_of(image, 230, 159, 0), 300) << name;
    } else {
      EXPECT_GT(pixels_of(image, 0, 114, 178), 300) << name;
      EXPECT_LT(pixels_of(image, 230, 159, 0), 50) << name << ": no CLS1 in design 3";
    }
  }
}

TEST_F(StudyCli, PlotComparesTheContactPointApproachesInDesignOne) {
  if (!can_render()) GTEST_SKIP() << "no X display and no xvfb-run (apt-get install xvfb)";
  add_run(tree(), "d1-ps3", 1, "ps3", 0.2);
  add_run(tree(), "d1-ps3-cp1", 1, "ps3", 0.15);
  {
    // Approach #1: the same run.json with polyhedra.contact_points = 1.
    SyntheticRunJson json;
    json.shape = "ps3";
    json.contact_points = "1";
    json.initial_mass = 40 * 0.15;
    write_run_json(tree() / "d1-ps3-cp1", json);
  }
  const fs::path out = scratch_.path() / "plots";
  const CliResult r = run_post(scratch_, "plot " + quoted(tree()) + fitting() + " --out " + quoted(out));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::exists(out / "approaches_design1.png")) << r.out;
}

}  // namespace
}  // namespace polydem
