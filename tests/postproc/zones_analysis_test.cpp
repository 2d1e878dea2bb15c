// The zones analysis on synthetic velocity fields whose verdicts are known by construction: plug flow
// (mass flow), a moving core between still walls (core flow), the wall/centre ratio just above and just
// below the threshold, walls that move only above a height (the core height), a still bed (no flow),
// an empty and a nearly empty hopper (not enough bodies), a sloped hopper. Fields are steady: bodies sit
// on a lattice and carry the velocity of the field at their place, so every average is known exactly.
// The run-directory tests write the frames with VTK's own XML writer, as the solver's contract says
// (zone_run_writer.hpp).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "polydem_post/archived_run.hpp"
#include "polydem_post/errors.hpp"
#include "polydem_post/zone_analysis.hpp"
#include "polydem_post/zone_run_info.hpp"
#include "polydem_post/zone_table.hpp"
#include "synthetic_run.hpp"
#include "zone_run_writer.hpp"

namespace polydem {
namespace {

namespace fs = std::filesystem;
using Vec = std::array<double, 3>;
using Field = std::function<Vec(const Vec&)>;  // velocity at a place, m/s

constexpr double kCell = 0.025;      // m, given explicitly so every test knows its cells
constexpr double kSpacing = 0.0125;  // m: 2 x 2 lattice sites per cell in x-z, at cell offsets 1/4, 3/4
constexpr double kBodyMass = 0.01;   // kg

ZoneHopper flat_hopper() {
  ZoneHopper hopper;
  hopper.width = 0.4;
  hopper.depth = 0.2;
  hopper.height = 1.0;
  hopper.orifice_width = 0.15;
  hopper.orifice_depth = 0.15;
  return hopper;
}

ZoneOptions options() {
  ZoneOptions o;
  o.cell_size = kCell;
  return o;
}

// A frame of bodies on the lattice x, z = (k + 1/2) kSpacing from the box's -x corner and the orifice
// plane, y in four rows, every site inside the hopper up to `bed_height`.
ZoneFrame lattice_frame(const ZoneHopper& hopper, double bed_height, const Field& field, double time = 1.7) {
  ZoneFrame frame;
  frame.time = time;
  frame.gate_open_end_time = 1.2;
  std::int64_t id = 0;
  for (double z = kSpacing / 2; z < bed_height; z += kSpacing) {
    for (double x = -hopper.width / 2 + kSpacing / 2; x < hopper.width / 2; x += kSpacing) {
      if (std::abs(x) > hopper.half_width_at(z)) continue;
      for (double y : {-0.075, -0.025, 0.025, 0.075}) {
        if (std::abs(y) > hopper.half_depth_at(z)) continue;
        const Vec p = {x, y, z};
        frame.id.push_back(id++);
        frame.mass.push_back(kBodyMass);
        frame.bounding_radius.push_back(0.005);
        frame.center.push_back(p);
        frame.velocity.push_back(field(p));
      }
    }
  }
  return frame;
}

std::vector<ZoneFrame> steady(const ZoneHopper& hopper, double bed_height, const Field& field,
                              int frames = 3) {
  std::vector<ZoneFrame> result;
  for (int f = 0; f < frames; ++f) result.push_back(lattice_frame(hopper, bed_height, field, 1.7 + 0.05 * f));
  return result;
}

ZoneReport analyse(const std::vector<ZoneFrame>& frames, const ZoneHopper& hopper, const ZoneOptions& o) {
  return analyse_zone_frames(frames, hopper, TimeWindow{1.7, 0.1}, o);
}

Vec down(double speed) {
  return {0.0, 0.0, -speed};
}

TEST(ZonesAnalysis, PlugFlowIsMassFlow) {
  const ZoneHopper hopper = flat_hopper();
  const ZoneReport r = analyse(steady(hopper, 0.3, [](const Vec&) { return down(0.2); }), hopper, options());
  EXPECT_EQ(r.verdict, FlowVerdict::kMassFlow) << r.reason;
  EXPECT_DOUBLE_EQ(r.index, 1.0);
  EXPECT_DOUBLE_EQ(r.stagnant_fraction, 0.0);
  EXPECT_DOUBLE_EQ(r.core_height, 0.0);
  EXPECT_DOUBLE_EQ(r.bed_height, 0.3);
  EXPECT_NEAR(r.orifice_velocity, 0.2, 1e-14) << "a mass-weighted mean of equal values, up to rounding";
  // 16 x 12 occupied cells of 2 x 2 x 4 bodies; the wall band is one cell column on each side.
  EXPECT_EQ(r.grid.nx, 16);
  EXPECT_DOUBLE_EQ(r.grid.occupancy[r.grid.index(3, 0, 5)], 16.0);
  EXPECT_DOUBLE_EQ(r.bands[5].wall_occupancy, 32.0);
  EXPECT_DOUBLE_EQ(r.bands[5].centre_occupancy, 16.0);
  EXPECT_EQ(r.grid.zone[r.grid.index(0, 0, 0)], CellZone::kFlowing);
  EXPECT_EQ(r.grid.zone[r.grid.index(0, 0, 12)], CellZone::kEmpty) << "above the bed";
}

TEST(ZonesAnalysis, MovingCoreBetweenStillWallsIsCoreFlow) {
  const ZoneHopper hopper = flat_hopper();
  const auto core = [](const Vec& p) { return std::abs(p[0]) < 0.075 ? down(0.5) : Vec{0.0, 0.0, 0.0}; };
  const ZoneReport r = analyse(steady(hopper, 0.3, core), hopper, options());
  EXPECT_EQ(r.verdict, FlowVerdict::kCoreFlow) << r.reason;
  EXPECT_DOUBLE_EQ(r.index, 0.0);
  // The still columns are x < -0.075 and x > 0.075: 5 of the 16 cell columns on each side.
  EXPECT_NEAR(r.stagnant_fraction, 10.0 / 16.0, 1e-14);
  EXPECT_DOUBLE_EQ(r.core_height, 0.3) << "the walls stand still up to the top of the bed";
  EXPECT_EQ(r.grid.zone[r.grid.index(0, 0, 4)], CellZone::kStagnant);
  EXPECT_EQ(r.grid.zone[r.grid.index(8, 0, 4)], CellZone::kFlowing);
  EXPECT_EQ(r.zone_at({-0.19, 0.0, 0.1}), CellZone::kStagnant);
  EXPECT_EQ(r.zone_at({0.0, 0.0, 0.1}), CellZone::kFlowing);
  EXPECT_EQ(r.zone_at({0.0, 0.0, -0.01}), CellZone::kOutside) << "below the orifice plane";
}

// The wall band moves at `ratio` times the rest: the index is the ratio.
ZoneReport wall_ratio(double ratio) {
  const ZoneHopper hopper = flat_hopper();
  const auto field = [ratio](const Vec& p) { return down(std::abs(p[0]) > 0.175 ? 0.5 * ratio : 0.5); };
  return analyse(steady(hopper, 0.3, field), hopper, options());
}

TEST(ZonesAnalysis, TheThresholdSeparatesTheVerdicts) {
  const ZoneReport above = wall_ratio(0.3 * 1.01), below = wall_ratio(0.3 * 0.99);
  EXPECT_EQ(above.verdict, FlowVerdict::kMassFlow) << above.reason;
  EXPECT_EQ(below.verdict, FlowVerdict::kCoreFlow) << below.reason;
  EXPECT_NEAR(above.index, 0.303, 1e-12);
  EXPECT_NEAR(below.index, 0.297, 1e-12);
  // A stated threshold moves the verdict with it.
  ZoneOptions strict = options();
  strict.mass_flow_threshold = 0.31;
  const ZoneHopper hopper = flat_hopper();
  const auto field = [](const Vec& p) { return down(std::abs(p[0]) > 0.175 ? 0.5 * 0.303 : 0.5); };
  EXPECT_EQ(analyse(steady(hopper, 0.3, field), hopper, strict).verdict, FlowVerdict::kCoreFlow);
}

TEST(ZonesAnalysis, WallsMovingOnlyAboveAHeightGiveTheCoreHeight) {
  const ZoneHopper hopper = flat_hopper();
  // Below 0.1 m the outer columns stand still (dead zones in the corners); above, everything moves.
  const auto field = [](const Vec& p) {
    return p[2] < 0.1 && std::abs(p[0]) > 0.075 ? Vec{0, 0, 0} : down(0.4);
  };
  const ZoneReport r = analyse(steady(hopper, 0.3, field), hopper, options());
  EXPECT_DOUBLE_EQ(r.core_height, 0.1);
  EXPECT_DOUBLE_EQ(r.bands[3].index, 0.0);
  EXPECT_DOUBLE_EQ(r.bands[4].index, 1.0);
  // Pooled over the 12 bands with equal samples: 8 of them move at the walls.
  EXPECT_NEAR(r.index, 8.0 / 12.0, 1e-12);
  EXPECT_EQ(r.verdict, FlowVerdict::kMassFlow);
  EXPECT_NEAR(r.stagnant_fraction, (4.0 * 10.0) / (12.0 * 16.0), 1e-12);
}

TEST(ZonesAnalysis, AStillBedIsNoFlow) {
  const ZoneHopper hopper = flat_hopper();
  const ZoneReport r = analyse(steady(hopper, 0.3,
                                      [](const Vec&) {
                                        return Vec{0, 0, 0};
                                      }),
                               hopper, options());
  EXPECT_EQ(r.verdict, FlowVerdict::kNoFlow);
  EXPECT_NE(r.reason.find("orifice velocity 0 m/s is below 0.01 m/s"), std::string::npos) << r.reason;
  EXPECT_DOUBLE_EQ(r.stagnant_fraction, 1.0);
  EXPECT_TRUE(std::isnan(r.index));
}

TEST(ZonesAnalysis, AnArchAboveAnEmptyOrificeIsNoFlow) {
  const ZoneHopper hopper = flat_hopper();
  std::vector<ZoneFrame> frames = steady(hopper, 0.3, [](const Vec&) { return Vec{0, 0, 0}; });
  for (ZoneFrame& frame : frames) {
    // Remove every body within one cell above the orifice.
    ZoneFrame kept = frame;
    kept.id.clear(), kept.mass.clear(), kept.bounding_radius.clear(), kept.center.clear(),
        kept.velocity.clear();
    for (std::size_t b = 0; b < frame.id.size(); ++b) {
      const auto& p = frame.center[b];
      if (p[2] < kCell && std::abs(p[0]) < 0.1) continue;
      kept.id.push_back(frame.id[b]), kept.mass.push_back(frame.mass[b]);
      kept.bounding_radius.push_back(frame.bounding_radius[b]);
      kept.center.push_back(p), kept.velocity.push_back(frame.velocity[b]);
    }
    frame = kept;
  }
  const ZoneReport r = analyse(frames, hopper, options());
  EXPECT_EQ(r.verdict, FlowVerdict::kNoFlow);
  EXPECT_NE(r.reason.find("no bodies above the orifice"), std::string::npos) << r.reason;
}

TEST(ZonesAnalysis, EmptyAndNearlyEmptyHoppersHaveNotEnoughBodies) {
  const ZoneHopper hopper = flat_hopper();
  ZoneFrame empty = lattice_frame(hopper, 0.0, [](const Vec&) { return down(1.0); });
  ASSERT_TRUE(empty.id.empty());
  const ZoneReport none = analyse({empty, empty}, hopper, options());
  EXPECT_EQ(none.verdict, FlowVerdict::kNotEnoughBodies);
  EXPECT_NE(none.reason.find("holds 0 bodies per frame"), std::string::npos) << none.reason;
  EXPECT_TRUE(std::isnan(none.index));

  // One layer over the floor (32 x 4 = 128 bodies) cut to 30.
  ZoneFrame few = lattice_frame(hopper, kSpacing, [](const Vec&) { return down(1.0); });
  few.id.resize(30), few.mass.resize(30), few.bounding_radius.resize(30), few.center.resize(30);
  few.velocity.resize(30);
  const ZoneReport nearly = analyse({few, few, few}, hopper, options());
  EXPECT_EQ(nearly.verdict, FlowVerdict::kNotEnoughBodies);
  EXPECT_NE(nearly.reason.find("holds 30 bodies per frame over the window, fewer than the 100"),
            std::string::npos)
      << nearly.reason;
}

TEST(ZonesAnalysis, NoBandWithWallAndCentreIsNotEnoughBodies) {
  const ZoneHopper hopper = flat_hopper();
  // A full bed in the middle only: no body next to the walls.
  ZoneFrame frame = lattice_frame(hopper, 0.3, [](const Vec&) { return down(0.3); });
  ZoneFrame middle = frame;
  middle.id.clear(), middle.mass.clear(), middle.bounding_radius.clear(), middle.center.clear();
  middle.velocity.clear();
  for (std::size_t b = 0; b < frame.id.size(); ++b) {
    if (std::abs(frame.center[b][0]) > 0.1) continue;
    middle.id.push_back(frame.id[b]), middle.mass.push_back(frame.mass[b]);
    middle.bounding_radius.push_back(frame.bounding_radius[b]);
    middle.center.push_back(frame.center[b]), middle.velocity.push_back(frame.velocity[b]);
  }
  const ZoneReport r = analyse({middle}, hopper, options());
  EXPECT_EQ(r.verdict, FlowVerdict::kNotEnoughBodies);
  EXPECT_NE(r.reason.find("no height band holds"), std::string::npos) << r.reason;
}

TEST(ZonesAnalysis, SlopedWallsAreFollowedAndCellsBelowThemAreOutside) {
  ZoneHopper hopper = flat_hopper();
  hopper.hopper_angle_deg = 60.0;
  // Mass flow in the sloped section: every body moves.
  const ZoneReport r = analyse(steady(hopper, 0.35, [](const Vec&) { return down(0.3); }), hopper, options());
  EXPECT_EQ(r.verdict, FlowVerdict::kMassFlow) << r.reason;
  EXPECT_DOUBLE_EQ(r.index, 1.0);
  // At z = 0-0.025 the interior is |x| <= 0.075 + z / tan 60: the wall band sits at the sloped wall.
  EXPECT_GT(r.bands[0].wall_occupancy, 0.0);
  EXPECT_EQ(r.grid.zone[r.grid.index(0, 0, 0)], CellZone::kOutside);
  EXPECT_EQ(r.grid.zone[r.grid.index(8, 0, 0)], CellZone::kFlowing);
  EXPECT_NEAR(hopper.section_height(), 0.125 * std::tan(60.0 * M_PI / 180.0), 1e-15);
}

TEST(ZonesAnalysis, ThreeDimensionalGridHasTheDepthInCells) {
  const ZoneHopper hopper = flat_hopper();
  ZoneOptions o = options();
  o.grid_3d = true;
  const ZoneReport r = analyse(steady(hopper, 0.3, [](const Vec&) { return down(0.2); }), hopper, o);
  ASSERT_TRUE(r.grid_3d.has_value());
  EXPECT_EQ(r.grid_3d->ny, 8);
  EXPECT_EQ(r.grid_3d->nx, 16);
  // y rows at -0.075, -0.025, 0.025, 0.075 fall in cells 1, 3, 4, 6; each holds 2 x 2 bodies per frame.
  EXPECT_DOUBLE_EQ(r.grid_3d->occupancy[r.grid_3d->index(2, 1, 2)], 4.0);
  EXPECT_EQ(r.grid_3d->zone[r.grid_3d->index(2, 1, 2)], CellZone::kFlowing);
  EXPECT_EQ(r.grid_3d->zone[r.grid_3d->index(2, 0, 2)], CellZone::kEmpty);
}

TEST(ZonesAnalysis, OptionsOutOfRangeAreRefused) {
  const ZoneHopper hopper = flat_hopper();
  const auto frames = steady(
      hopper, 0.1, [](const Vec&) { return down(0.2); }, 1);
  for (auto change : std::vector<std::function<void(ZoneOptions&)>>{
           [](ZoneOptions& o) { o.cell_size = 0.0; }, [](ZoneOptions& o) { o.window_length = -1.0; },
           [](ZoneOptions& o) { o.mass_flow_threshold = 0.0; },
           [](ZoneOptions& o) { o.stagnant_fraction = 1.0; }, [](ZoneOptions& o) { o.min_occupancy = 0.0; },
           [](ZoneOptions& o) { o.cell_size = 0.3; }}) {
    ZoneOptions o = options();
    change(o);
    EXPECT_THROW(analyse(frames, hopper, o), RequestError);
  }
}

// --- Run directories on disk ---------------------------------------------------------------------------

using test::DiskBody;

class ZonesRunDir : public ::testing::Test {
 protected:
  // Frames at t = 0, 0.05, ..., the same bodies in each (none from frame empty_from on); run.pvd and a
  // finished run.json.
  void write_run(int frame_count, const std::vector<DiskBody>& bodies, double json_gate_open_end,
                 int empty_from = -1) const {
    test::write_disk_frames(dir_, frame_count, bodies, gate_open_end_, empty_from);
    write_run_json(json_gate_open_end, "");
  }

  // A finished run's run.json (every scene value as text), without the scene key `omit` when it is not
  // empty.
  void write_run_json(double json_gate_open_end, const std::string& omit) const {
    test::DiskRunJson json;
    json.gate_open_end = json_gate_open_end;
    json.omit = omit;
    test::write_disk_run_json(dir_, json);
  }

  // The lattice bed of lattice_frame, as disk bodies of `points` points each.
  static std::vector<DiskBody> bed(const Field& field, int points) {
    const ZoneFrame frame = lattice_frame(flat_hopper(), 0.1, field);
    std::vector<DiskBody> bodies;
    for (std::size_t b = 0; b < frame.id.size(); ++b) {
      bodies.push_back(DiskBody{frame.id[b], frame.center[b], frame.velocity[b], points});
    }
    return bodies;
  }

  ScratchDir scratch_;  // removed with the fixture
  const fs::path dir_ = scratch_.path();
  double gate_open_end_ = 0.2;
};

TEST_F(ZonesRunDir, DefaultWindowAndClustersCountedOnce) {
  const auto core = [](const Vec& p) { return std::abs(p[0]) < 0.075 ? down(0.5) : Vec{0.0, 0.0, 0.0}; };
  write_run(41, bed(core, 3), gate_open_end_);
  const ZoneRunInfo info = read_zone_run_info(dir_);
  EXPECT_EQ(info.shape, "cls1");
  const ZoneReport r = analyse_zones(dir_, info, options());
  // 0.2 + 0.5 = 0.7 s for 1 s: the frames at 0.7, 0.75, ..., 1.7 s.
  EXPECT_EQ(r.frame_times.size(), 21u);
  EXPECT_NEAR(r.frame_times.front(), 0.7, 1e-12);
  EXPECT_NEAR(r.frame_times.back(), 1.7, 1e-12);
  EXPECT_EQ(r.verdict, FlowVerdict::kCoreFlow);
  EXPECT_NEAR(r.stagnant_fraction, 10.0 / 16.0, 1e-14);
  // Three points per body, but each body once: 16 bodies in a full cell, as with one point each.
  EXPECT_DOUBLE_EQ(r.grid.occupancy[r.grid.index(3, 0, 2)], 16.0);
  EXPECT_NE(zones_result_line(r).find("zones result: core flow (index 0 < 0.3), stagnant 62.5 % of the bed"),
            std::string::npos)
      << zones_result_line(r);
}

// An archived run (archived_run.hpp) has no frames; its archive.json holds the row its frames gave, and
// the table shows that row, for the options it was measured with and no others.
TEST_F(ZonesRunDir, AnArchivedRunGivesTheTableTheRowItsFramesGave) {
  const auto core = [](const Vec& p) { return std::abs(p[0]) < 0.075 ? down(0.5) : Vec{0.0, 0.0, 0.0}; };
  const fs::path live = dir_ / "live" / "d1-cls1", kept = dir_ / "kept" / "d1-cls1";
  fs::create_directories(live);
  test::write_disk_frames(live, 41, bed(core, 1), gate_open_end_);
  test::write_disk_run_json(live, {});
  const ZoneTable from_frames = build_zone_table(dir_ / "live", options());
  ASSERT_EQ(from_frames.entries.size(), 1u);
  ASSERT_TRUE(from_frames.entries[0].report);

  const nlohmann::json row = zone_archive_row(from_frames.entries[0].report, "", options());
  test::write_disk_archive(live, kept, row, nullptr);
  const ZoneTable from_archive = build_zone_table(dir_ / "kept", options());
  ASSERT_EQ(from_archive.entries.size(), 1u);
  EXPECT_TRUE(from_archive.entries[0].archived);
  EXPECT_EQ(zone_table_csv(from_archive), zone_table_csv(from_frames));
  const std::string md = zone_table_markdown(from_archive);
  EXPECT_NE(md.find("1 of the cells are from archived runs"), std::string::npos) << md;
  EXPECT_EQ(md.substr(0, md.find("\n1 of the cells")),
            zone_table_markdown(from_frames).substr(0, md.find("\n1 of the cells")));

  ZoneOptions other = options();
  other.mass_flow_threshold = 0.5;
  const ZoneTable asked_otherwise = build_zone_table(dir_ / "kept", other);
  EXPECT_FALSE(asked_otherwise.entries[0].report);
  EXPECT_NE(asked_otherwise.entries[0].unanswered.find("archived with other zone options"), std::string::npos)
      << asked_otherwise.entries[0].unanswered;

  test::write_disk_archive(live, kept, nullptr, nullptr);
  const ZoneTable without_row = build_zone_table(dir_ / "kept", options());
  EXPECT_NE(without_row.entries[0].unanswered.find("archived without a zones row"), std::string::npos);
}

TEST_F(ZonesRunDir, AWindowOverAnEmptiedHopperHasNotEnoughBodies) {
  // The hopper is empty from t = 0.5 s on; the default window is 0.7-1.7 s.
  write_run(35, bed([](const Vec&) { return down(0.2); }, 1), gate_open_end_, 10);
  ZoneOptions o;  // the cell size from the run's first frame, which still holds the fill
  const ZoneReport r = analyse_zones(dir_, read_zone_run_info(dir_), o);
  EXPECT_EQ(r.verdict, FlowVerdict::kNotEnoughBodies);
  EXPECT_DOUBLE_EQ(r.cell_size, 0.01);
  EXPECT_NE(r.reason.find("holds 0 bodies per frame"), std::string::npos) << r.reason;
}

TEST_F(ZonesRunDir, GateTimeOfRunJsonMustMatchTheFrames) {
  write_run(3, bed([](const Vec&) { return down(0.2); }, 1), 1.2);
  try {
    analyse_zones(dir_, read_zone_run_info(dir_), options());
    FAIL() << "no error";
  } catch (const InputError& error) {
    EXPECT_NE(std::string(error.what()).find("hopper.gate_open_end is 1.2 s but the frames say 0.2 s"),
              std::string::npos)
        << error.what();
  }
}

TEST_F(ZonesRunDir, WindowOutsideTheFramesNamesTheRange) {
  write_run(5, bed([](const Vec&) { return down(0.2); }, 1), gate_open_end_);
  ZoneOptions o = options();
  o.window_start = 0.1;
  o.window_length = 0.5;
  try {
    analyse_zones(dir_, read_zone_run_info(dir_), o);
    FAIL() << "no error";
  } catch (const RequestError& error) {
    EXPECT_NE(std::string(error.what()).find("window 0.1-0.6 s is not covered by the frames"),
              std::string::npos)
        << error.what();
    EXPECT_NE(std::string(error.what()).find("(t = 0 to 0.2 s)"), std::string::npos) << error.what();
  }
}

TEST_F(ZonesRunDir, RunJsonWithoutAHopperKeyIsNamed) {
  write_run(1, {}, gate_open_end_);
  write_run_json(gate_open_end_, "hopper.orifice_depth");
  try {
    read_zone_run_info(dir_);
    FAIL() << "no error";
  } catch (const InputError& error) {
    EXPECT_NE(std::string(error.what()).find("run.json: lacks 'hopper.orifice_depth'"), std::string::npos)
        << error.what();
  }
  std::ofstream(dir_ / "run.json") << "{not json";
  EXPECT_THROW(read_zone_run_info(dir_), InputError);
}

}  // namespace
}  // namespace polydem
