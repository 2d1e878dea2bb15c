// The heap measure on beds built so that their answer is known: a wedge whose surface rises at a chosen
// angle on each side of the orifice (the fit then returns that angle to rounding), with the things the
// measure must not see added one at a time: bodies stacked against the side and front walls, a single
// tall column, discharged bodies, bodies over the orifice, a bare floor at the toe. Then the cases that
// cannot be measured, and a run directory on disk (frame choice, messages).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <sys/wait.h>

#include "polydem_post/archived_run.hpp"
#include "polydem_post/errors.hpp"
#include "polydem_post/heap_profile.hpp"
#include "polydem_post/zone_run_info.hpp"
#include "synthetic_run.hpp"
#include "zone_run_writer.hpp"

namespace polydem {
namespace {

namespace fs = std::filesystem;

constexpr double kPi = 3.14159265358979323846;
constexpr double kColumn = 0.025;  // m: the default column width, the bodies' bounding diameter
constexpr double kRadius = kColumn / 2;

ZoneHopper flat_hopper() {
  ZoneHopper hopper;
  hopper.width = 0.4;
  hopper.depth = 0.2;
  hopper.height = 1.0;
  hopper.orifice_width = 0.15;
  hopper.orifice_depth = 0.15;
  return hopper;
}

double tan_deg(double degrees) {
  return std::tan(degrees * kPi / 180.0);
}

struct Bed {
  ZoneFrame frame;
  void add(double x, double y, double z, double radius = kRadius) {
    frame.id.push_back(static_cast<std::int64_t>(frame.id.size()));
    frame.mass.push_back(0.01);
    frame.bounding_radius.push_back(radius);
    frame.center.push_back({x, y, z});
    frame.velocity.push_back({0.0, 0.0, 0.0});
  }
};

// Rows of 25 mm columns from each side wall to the orifice edge (five per side), eight columns deep.
// In each, bodies stacked from the floor so that the top of the highest lies exactly at
// base + (|x| - 0.075) tan(angle) at the column's centre: a wedge rising towards the wall. The row at the
// wall holds a stack `wall_height` high, leaning on it.
Bed wedge(double minus_deg, double plus_deg, double base = 0.02, double wall_height = 0.5) {
  Bed bed;
  for (int sign : {-1, 1}) {
    const double slope = tan_deg(sign < 0 ? minus_deg : plus_deg);
    for (int r = 0; r < 5; ++r) {  // r = 0: the row against the wall
      const double distance = 0.2 - (r + 0.5) * kColumn;
      const double top = r == 0 ? wall_height : base + (distance - 0.075) * slope;
      for (int j = 0; j < 8; ++j) {
        const double y = -0.1 + (j + 0.5) * kColumn;
        bed.add(sign * distance, y, top - kRadius);
        for (double z = top - 3 * kRadius; z > 0.0; z -= 2 * kRadius) bed.add(sign * distance, y, z);
      }
    }
  }
  return bed;
}

HeapReport measure(const Bed& bed, const HeapOptions& options = {}) {
  return analyse_heap_frame(bed.frame, flat_hopper(), options);
}

TEST(HeapProfile, AWedgeGivesItsAngleOnEachSide) {
  const HeapReport r = measure(wedge(35.0, 55.0));
  EXPECT_DOUBLE_EQ(r.column_width, kColumn);
  EXPECT_EQ(r.profile_columns, 6);  // eight deep, one left out at each of the front and back walls
  ASSERT_TRUE(r.minus_x.measured) << r.minus_x.reason;
  ASSERT_TRUE(r.plus_x.measured) << r.plus_x.reason;
  EXPECT_NEAR(r.minus_x.angle_deg, 35.0, 1e-9);
  EXPECT_NEAR(r.plus_x.angle_deg, 55.0, 1e-9);
  EXPECT_NEAR(r.mean_angle_deg, 45.0, 1e-9);
  EXPECT_NEAR(r.minus_x.r2, 1.0, 1e-12);
  // Four rows fitted per side; the fifth, against the wall, reported but not fitted.
  ASSERT_EQ(r.plus_x.distance.size(), 5u);
  EXPECT_EQ(std::count(r.plus_x.fitted.begin(), r.plus_x.fitted.end(), true), 4);
  EXPECT_FALSE(r.plus_x.fitted.back());
  EXPECT_NEAR(r.plus_x.wall_height, 0.5, 1e-12);
  EXPECT_NEAR(r.plus_x.distance.front(), 0.0875, 1e-12);
  const std::string line = heap_result_line(r);
  EXPECT_NE(line.find("-x side 35 deg"), std::string::npos) << line;
  EXPECT_NE(line.find("+x side 55 deg"), std::string::npos) << line;
  EXPECT_NE(line.find("drained angle 45 deg"), std::string::npos) << line;
}

TEST(HeapProfile, TheWallRowDoesNotChangeTheAngle) {
  for (double wall : {0.0, 0.2, 0.9}) {
    const HeapReport r = measure(wedge(40.0, 40.0, 0.02, wall));
    EXPECT_NEAR(r.mean_angle_deg, 40.0, 1e-9) << "wall row " << wall << " m";
  }
}

// Bodies 0.4 m high along the front and back walls, over the whole width, `columns` columns deep.
Bed held_up_by_the_front_and_back(int columns) {
  Bed bed = wedge(30.0, 30.0);
  for (int j = 0; j < columns; ++j) {
    for (double y : {-0.1 + (j + 0.5) * kColumn, 0.1 - (j + 0.5) * kColumn}) {
      for (int i = 0; i < 16; ++i) bed.add(-0.2 + (i + 0.5) * kColumn, y, 0.4);
    }
  }
  return bed;
}

TEST(HeapProfile, BodiesHeldUpByTheFrontAndBackWallsAreLeftOut) {
  // One column at each wall: outside the default clearance.
  EXPECT_NEAR(measure(held_up_by_the_front_and_back(1)).mean_angle_deg, 30.0, 1e-9);
  // Three at each: four of the six profile columns are held up, so the median is theirs...
  EXPECT_GT(std::abs(measure(held_up_by_the_front_and_back(3)).mean_angle_deg - 30.0), 1.0);
  // ... unless the clearance leaves them out: the two middle columns remain.
  HeapOptions wide;
  wide.wall_clearance = 3 * kColumn;
  const HeapReport r = measure(held_up_by_the_front_and_back(3), wide);
  EXPECT_EQ(r.profile_columns, 2);
  EXPECT_NEAR(r.mean_angle_deg, 30.0, 1e-9);
}

TEST(HeapProfile, OneTallColumnDoesNotMoveTheMedian) {
  Bed bed = wedge(30.0, 30.0);
  bed.add(0.1375, -0.1 + 3.5 * kColumn, 0.6);  // one column of the +x side's third row, 0.6 m high
  const HeapReport r = measure(bed);
  EXPECT_NEAR(r.plus_x.angle_deg, 30.0, 1e-9);
}

TEST(HeapProfile, DischargedBodiesAndBodiesOverTheOrificeAreNotTheHeap) {
  Bed bed = wedge(30.0, 50.0);
  for (int k = -7; k <= 7; ++k) bed.add(0.01 * k, 0.0, 0.3);  // 15 falling through the orifice
  bed.add(0.15, 0.0, -0.5);                                   // discharged, below the plane
  bed.add(-0.15, 0.0, -kRadius - 1e-9);                       // just discharged
  const HeapReport r = measure(bed);
  EXPECT_NEAR(r.minus_x.angle_deg, 30.0, 1e-9);
  EXPECT_NEAR(r.plus_x.angle_deg, 50.0, 1e-9);
  EXPECT_EQ(r.bodies_in_hopper, measure(wedge(30.0, 50.0)).bodies_in_hopper + 15);
}

TEST(HeapProfile, TheBareFloorAtTheToeIsNotFitted) {
  // A 45-degree slope that reaches the floor before the orifice edge: the row nearest the orifice has
  // no body (its would-be top is below the floor), so it is left out and the slope is still 45 degrees.
  Bed bed;
  for (int r = 1; r < 5; ++r) {
    const double distance = 0.2 - (r + 0.5) * kColumn;
    const double top = (distance - 0.1) * tan_deg(45.0);
    for (int j = 0; j < 8; ++j) {
      if (top <= 0.0) continue;
      bed.add(distance, -0.1 + (j + 0.5) * kColumn, top - kRadius);
    }
  }
  const HeapReport r = measure(bed);
  ASSERT_TRUE(r.plus_x.measured) << r.plus_x.reason;
  EXPECT_NEAR(r.plus_x.angle_deg, 45.0, 1e-9);
  EXPECT_FALSE(r.plus_x.fitted.front());
  EXPECT_DOUBLE_EQ(r.plus_x.height.front(), 0.0);
  // The -x side is bare: nothing to fit, and it says so; the drained angle is the +x side's.
  EXPECT_FALSE(r.minus_x.measured);
  EXPECT_NE(r.minus_x.reason.find("0 rows of columns with bodies"), std::string::npos) << r.minus_x.reason;
  EXPECT_NEAR(r.mean_angle_deg, 45.0, 1e-9);
}

TEST(HeapProfile, TwoRowsAreNotAnAngle) {
  Bed bed;
  for (int r = 1; r <= 2; ++r) {
    for (int j = 0; j < 8; ++j) bed.add(0.2 - (r + 0.5) * kColumn, -0.1 + (j + 0.5) * kColumn, 0.1);
  }
  const HeapReport r = measure(bed);
  EXPECT_FALSE(r.plus_x.measured);
  EXPECT_NE(r.plus_x.reason.find("2 rows"), std::string::npos) << r.plus_x.reason;
  EXPECT_NE(r.plus_x.reason.find("needs 3"), std::string::npos) << r.plus_x.reason;
  EXPECT_TRUE(std::isnan(r.mean_angle_deg));
  EXPECT_NE(heap_result_line(r).find("+x side not measured"), std::string::npos);
}

TEST(HeapProfile, AnEmptyHopperSaysSo) {
  Bed bed;
  bed.add(0.0, 0.0, -1.0);  // only a discharged body
  const HeapReport r = measure(bed);
  EXPECT_EQ(r.bodies_in_hopper, 0u);
  EXPECT_FALSE(r.minus_x.measured);
  EXPECT_EQ(r.minus_x.reason, "no body in the hopper");
  EXPECT_TRUE(std::isnan(r.mean_angle_deg));
  EXPECT_NE(heap_result_line(r).find("0 bodies in the hopper"), std::string::npos);
}

TEST(HeapProfile, TheColumnWidthIsTheMedianBoundingDiameterUnlessGiven) {
  Bed bed = wedge(30.0, 30.0);
  bed.add(0.0, 0.0, 0.5, 0.2);  // one big body over the orifice: not the median
  EXPECT_DOUBLE_EQ(measure(bed).column_width, kColumn);
  HeapOptions half;
  half.column_width = kColumn / 2;
  const HeapReport r = measure(wedge(30.0, 30.0), half);
  EXPECT_DOUBLE_EQ(r.column_width, kColumn / 2);
  EXPECT_EQ(r.plus_x.distance.size(), 10u);
}

TEST(HeapProfile, SlopedHoppersAndBadOptionsAreRefused) {
  ZoneHopper sloped = flat_hopper();
  sloped.hopper_angle_deg = 30.0;
  try {
    analyse_heap_frame(wedge(30.0, 30.0).frame, sloped, {});
    FAIL() << "no error";
  } catch (const RequestError& error) {
    EXPECT_NE(std::string(error.what()).find("flat bottom"), std::string::npos) << error.what();
    EXPECT_NE(std::string(error.what()).find("30 degrees"), std::string::npos) << error.what();
  }
  for (double width : {0.0, -0.01, std::nan(""), 0.15}) {
    HeapOptions o;
    o.column_width = width;
    EXPECT_THROW(measure(wedge(30.0, 30.0), o), RequestError) << width;
  }
  HeapOptions wide;
  wide.wall_clearance = 0.09;  // leaves 0.02 m between the front and back clearances: no 25 mm column
  try {
    measure(wedge(30.0, 30.0), wide);
    FAIL() << "no error";
  } catch (const RequestError& error) {
    EXPECT_NE(std::string(error.what()).find("leaves no column"), std::string::npos) << error.what();
  }
  HeapOptions negative;
  negative.wall_clearance = -1.0;
  EXPECT_THROW(measure(wedge(30.0, 30.0), negative), RequestError);
}

// --- A run directory on disk ----------------------------------------------------------------------------

class HeapRunDir : public ::testing::Test {
 protected:
  // Three frames (0, 0.05, 0.1 s): the first two hold the 30/50-degree wedge, the last a 40-degree one.
  void write_run(const test::DiskRunJson& json = {}) const {
    test::write_disk_frames(dir_, 3, bodies(wedge(30.0, 50.0)), 0.2);
    test::write_disk_frame(dir_ / "particles_000002.vtu", 0.1, bodies(wedge(40.0, 40.0)), 0.2);
    test::write_disk_run_json(dir_, json);
  }
  static std::vector<test::DiskBody> bodies(const Bed& bed) {
    std::vector<test::DiskBody> out;
    for (std::size_t b = 0; b < bed.frame.id.size(); ++b) {
      test::DiskBody body{bed.frame.id[b], bed.frame.center[b], {0.0, 0.0, 0.0}, 2};
      body.bounding_radius = bed.frame.bounding_radius[b];
      out.push_back(body);
    }
    return out;
  }

  ScratchDir scratch_;  // removed with the fixture
  const fs::path dir_ = scratch_.path();
};

TEST_F(HeapRunDir, TheLastFrameByDefaultAndAnyFrameByItsTime) {
  write_run();
  const ZoneRunInfo info = read_zone_run_info(dir_);
  const HeapReport last = analyse_heap(dir_, info, {});
  EXPECT_DOUBLE_EQ(last.time, 0.1);
  EXPECT_NEAR(last.mean_angle_deg, 40.0, 1e-9);
  HeapOptions at;
  at.time = 0.05;
  const HeapReport earlier = analyse_heap(dir_, info, at);
  EXPECT_NEAR(earlier.minus_x.angle_deg, 30.0, 1e-9);
  EXPECT_NEAR(earlier.plus_x.angle_deg, 50.0, 1e-9);
  // Two points per body (a cluster's sub-spheres), each body counted once.
  EXPECT_EQ(earlier.bodies_in_hopper, wedge(30.0, 50.0).frame.id.size());
}

TEST_F(HeapRunDir, TheSeriesHasEveryFrameFromItsStart) {
  write_run();
  const ZoneRunInfo info = read_zone_run_info(dir_);
  const auto all = analyse_heap_series(dir_, info, {}, 0.0);
  ASSERT_EQ(all.size(), 3u);
  EXPECT_NEAR(all[0].plus_x.angle_deg, 50.0, 1e-9);
  EXPECT_NEAR(all[2].plus_x.angle_deg, 40.0, 1e-9);
  const auto later = analyse_heap_series(dir_, info, {}, 0.05);
  ASSERT_EQ(later.size(), 2u);
  EXPECT_DOUBLE_EQ(later.front().time, 0.05);
  const std::string csv = heap_series_csv(later);
  EXPECT_EQ(csv.substr(0, csv.find('\n')),
            "time_s,bodies_in_hopper,minus_x_deg,plus_x_deg,drained_angle_deg,minus_x_wall_height_m,"
            "plus_x_wall_height_m");
  EXPECT_NE(csv.find("\n0.1," + std::to_string(later.back().bodies_in_hopper) + ",40,40,40,"),
            std::string::npos)
      << csv;
  try {
    analyse_heap_series(dir_, info, {}, 1.0);
    FAIL() << "no error";
  } catch (const RequestError& error) {
    EXPECT_NE(std::string(error.what()).find("no frame of"), std::string::npos) << error.what();
    EXPECT_NE(std::string(error.what()).find("the last is at 0.1 s"), std::string::npos) << error.what();
  }
}

TEST_F(HeapRunDir, ATimeBetweenFramesNamesTheNearest) {
  write_run();
  HeapOptions at;
  at.time = 0.07;
  try {
    analyse_heap(dir_, read_zone_run_info(dir_), at);
    FAIL() << "no error";
  } catch (const RequestError& error) {
    EXPECT_NE(std::string(error.what()).find("no frame of"), std::string::npos) << error.what();
    EXPECT_NE(std::string(error.what()).find("the nearest are at 0 s, 0.05 s, 0.1 s"), std::string::npos)
        << error.what();
  }
}

// A frame whose own time is not the time run.pvd lists it at is another run's frame, or a renamed one:
// the angle would be reported at the wrong time, so the frame is refused, by one run and by the series.
TEST_F(HeapRunDir, AFrameWhoseTimeDisagreesWithRunPvdIsRefused) {
  write_run();
  test::write_disk_frame(dir_ / "particles_000002.vtu", 0.3, bodies(wedge(40.0, 40.0)), 0.2);
  const ZoneRunInfo info = read_zone_run_info(dir_);
  for (bool series : {false, true}) {
    try {
      if (series) {
        analyse_heap_series(dir_, info, {}, 0.0);
      } else {
        analyse_heap(dir_, info, {});
      }
      FAIL() << "no error" << (series ? " (series)" : "");
    } catch (const InputError& error) {
      const std::string what = error.what();
      EXPECT_NE(what.find("particles_000002.vtu"), std::string::npos) << what;
      EXPECT_NE(what.find("field data time 0.3 s disagrees with its run.pvd timestep 0.1 s"),
                std::string::npos)
          << what;
    }
  }
  HeapOptions earlier;  // a frame that agrees is still measured
  earlier.time = 0.05;
  EXPECT_NEAR(analyse_heap(dir_, info, earlier).plus_x.angle_deg, 50.0, 1e-9);
}

TEST_F(HeapRunDir, AnUnfinishedRunIsRefusedUnlessAllowed) {
  test::DiskRunJson json;
  json.status = "failed";
  write_run(json);
  const ZoneRunInfo info = read_zone_run_info(dir_);
  EXPECT_THROW(require_finished(info), InputError);
  EXPECT_THROW(analyse_heap(dir_, info, {}), InputError);
  HeapOptions allow;
  allow.unfinished = UnfinishedRun::kAllow;
  EXPECT_NEAR(analyse_heap(dir_, info, allow).mean_angle_deg, 40.0, 1e-9);
}

TEST_F(HeapRunDir, TheTableTakesFlatRunsAndLeavesOutSlopedOnes) {
  const fs::path flat = dir_ / "d1-cls1", sloped = dir_ / "d3-cls1";
  for (const fs::path& d : {flat, sloped}) fs::create_directories(d);
  test::write_disk_frames(flat, 2, bodies(wedge(30.0, 50.0)), 0.2);
  test::write_disk_run_json(flat, {});
  test::write_disk_frames(sloped, 2, {}, 0.2);
  test::DiskRunJson sloped_json;
  sloped_json.set = {{"hopper.design", "3"}, {"hopper.hopper_angle_deg", "30"}};
  test::write_disk_run_json(sloped, sloped_json);
  std::vector<fs::path> skipped;
  const auto entries = build_heap_table(dir_, {}, skipped);
  ASSERT_EQ(entries.size(), 1u);
  ASSERT_EQ(skipped.size(), 1u);
  EXPECT_EQ(skipped.front(), sloped);
  EXPECT_EQ(entries.front().row, "cls1");
  const std::string md = heap_table_markdown(entries);
  EXPECT_NE(md.find("| 1 | cls1 | 0.05 | "), std::string::npos) << md;
  EXPECT_NE(md.find("| 30 | 50 | 40 |"), std::string::npos) << md;
  const std::string csv = heap_table_csv(entries);
  EXPECT_EQ(
      csv.substr(0, csv.find('\n')),
      "run,design,shape,time_s,bodies_in_hopper,column_width_m,minus_x_deg,plus_x_deg,drained_angle_deg,"
      "minus_x_wall_height_m,plus_x_wall_height_m");
  EXPECT_NE(csv.find("d1-cls1,1,cls1,0.05,"), std::string::npos) << csv;
}

// An archived run (archived_run.hpp) gives the heap table the row its last frame gave, and refuses
// options it was not measured with.
TEST_F(HeapRunDir, AnArchivedRunGivesTheTableTheRowItsFramesGave) {
  const fs::path live = dir_ / "live" / "d1-cls1", kept = dir_ / "kept" / "d1-cls1";
  fs::create_directories(live);
  test::write_disk_frames(live, 2, bodies(wedge(30.0, 50.0)), 0.2);
  test::write_disk_run_json(live, {});
  std::vector<fs::path> skipped;
  const auto from_frames = build_heap_table(dir_ / "live", {}, skipped);
  ASSERT_EQ(from_frames.size(), 1u);

  test::write_disk_archive(live, kept, nullptr, heap_archive_row(from_frames[0].report));
  const auto from_archive = build_heap_table(dir_ / "kept", {}, skipped);
  ASSERT_EQ(from_archive.size(), 1u);
  EXPECT_TRUE(from_archive[0].archived);
  EXPECT_EQ(heap_table_csv(from_archive), heap_table_csv(from_frames));
  const std::string md = heap_table_markdown(from_archive);
  EXPECT_EQ(md.rfind(heap_table_markdown(from_frames), 0), 0u) << md;
  EXPECT_NE(md.find("1 of the rows are from archived runs"), std::string::npos) << md;

  HeapOptions wider;
  wider.column_width = 0.05;
  EXPECT_THROW(build_heap_table(dir_ / "kept", wider, skipped), RequestError);
  test::write_disk_archive(live, kept, nullptr, nullptr);
  EXPECT_THROW(build_heap_table(dir_ / "kept", {}, skipped), InputError);
}

// The command as a user runs it: the profile table, the result line last, the CSV; a time that is not a
// frame's is exit 2 with one line naming the nearest frames.
TEST_F(HeapRunDir, TheCommandPrintsTheProfileAndTheResultLine) {
  write_run();
  const auto run = [&](const std::string& arguments, std::string& out, std::string& err) {
    const fs::path out_file = dir_ / "cli.out", err_file = dir_ / "cli.err";
    const std::string command = std::string("'") + POLYDEM_POST_EXECUTABLE + "' heap '" + dir_.string() +
                                "' " + arguments + " >'" + out_file.string() + "' 2>'" + err_file.string() +
                                "'";
    const int status = std::system(command.c_str());
    const auto slurp = [](const fs::path& file) {
      std::ostringstream text;
      text << std::ifstream(file).rdbuf();
      return text.str();
    };
    out = slurp(out_file);
    err = slurp(err_file);
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  };
  std::string out, err;
  ASSERT_EQ(run("--csv '" + (dir_ / "profile.csv").string() + "'", out, err), 0) << err;
  EXPECT_EQ(err, "");
  EXPECT_EQ(out.rfind(" side   distance_m", 0), 0u) << out;
  const std::string last = out.substr(out.rfind('\n', out.size() - 2) + 1);
  EXPECT_EQ(last.rfind("heap result: t = 0.1 s, ", 0), 0u) << last;
  EXPECT_NE(last.find("drained angle 40 deg"), std::string::npos) << last;
  std::ifstream csv(dir_ / "profile.csv");
  std::string header;
  std::getline(csv, header);
  EXPECT_EQ(header, "side,distance_m,height_m,fitted");

  ASSERT_EQ(run("--series --from 0.05 --csv '" + (dir_ / "series.csv").string() + "'", out, err), 0) << err;
  std::ifstream series(dir_ / "series.csv");
  int lines = 0;
  for (std::string line; std::getline(series, line);) ++lines;
  EXPECT_EQ(lines, 3);  // the header and the frames at 0.05 and 0.1 s
  EXPECT_EQ(out.rfind("heap result: t = 0.1 s, ", 0), 0u) << out;

  EXPECT_EQ(run("--from 0.05", out, err), 2);  // --from without --series
  EXPECT_EQ(err.rfind("polydem-post heap: --from applies to --series", 0), 0u) << err;

  EXPECT_EQ(run("--time 0.07", out, err), 2);
  EXPECT_EQ(err.rfind("polydem-post heap: no frame of ", 0), 0u) << err;
  EXPECT_EQ(err.find('\n'), err.size() - 1) << "one line: " << err;
}

}  // namespace
}  // namespace polydem
