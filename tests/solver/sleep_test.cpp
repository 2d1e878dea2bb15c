// Resting bodies sleep (world.sleep = on, sleep.hpp): a settled bed falls asleep, a ball dropped on it or
// the opening gate wakes it, and what follows matches the same run with sleep off within the stated
// tolerances. The ledger stays exact throughout.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>

#include "polydem/error.hpp"
#include "test_scenes.hpp"

namespace polydem {
namespace {

// 1.5 kg of spheres (193) in design 1, the gate opening at gate_open (s).
Scene small_bed(bool sleep, double gate_open, double end_time) {
  return test::design1({"fill.mass=1.5", "hopper.gate_open_start=" + std::to_string(gate_open),
                        "hopper.gate_open_end=" + std::to_string(gate_open + 0.1),
                        "time.end_time=" + std::to_string(end_time),
                        std::string("world.sleep=") + (sleep ? "on" : "off")});
}

void run_to(Solver& solver, double t) {
  while (solver.world().time < t - 0.5 * solver.scene().time_step) solver.step();
}

double asleep_fraction(const World& w) {
  const auto n = static_cast<double>(w.body_count());
  return n > 0 ? static_cast<double>(std::count(w.asleep.begin(), w.asleep.end(), 1)) / n : 0.0;
}

void expect_ledger_exact(const Solver& solver) {
  const HopperMass m = solver.hopper_mass();
  EXPECT_EQ(m.in_hopper_ng + m.discharged_ng, solver.world().initial_mass_ng);
}

TEST(Sleep, SettledBedFallsAsleepAndTheLedgerStaysExact) {
  Solver on(small_bed(true, 5.0, 1.2), 1);
  Solver off(small_bed(false, 5.0, 1.2), 1);
  for (double t = 0.2; t <= 1.2 + 1e-9; t += 0.2) {
    run_to(on, t), run_to(off, t);
    expect_ledger_exact(on);
    std::cout << "t = " << t << " s: " << 100.0 * asleep_fraction(on.world()) << " % asleep\n";
  }
  // By 1.2 s the fill has settled: most of the bed sleeps, and nothing sleeps with sleep off.
  EXPECT_GT(asleep_fraction(on.world()), 0.8);
  EXPECT_EQ(asleep_fraction(off.world()), 0.0);
  EXPECT_GT(on.profile().asleep_body_steps, 0);
  EXPECT_EQ(off.profile().asleep_body_steps, 0);
  // A sleeping body is at rest and stays where it fell asleep.
  const World& w = on.world();
  for (std::size_t i = 0; i < w.body_count(); ++i) {
    if (!w.asleep[i]) continue;
    EXPECT_EQ(w.velocity[i].squaredNorm(), 0.0);
    EXPECT_EQ(w.angular_velocity[i].squaredNorm(), 0.0);
  }
  // The bed is where it is with sleep off: its mean height agrees to a tenth of a millimetre.
  double z_on = 0.0, z_off = 0.0;
  for (std::size_t i = 0; i < w.body_count(); ++i) z_on += w.position[i].z();
  for (std::size_t i = 0; i < off.world().body_count(); ++i) z_off += off.world().position[i].z();
  EXPECT_NEAR(z_on / w.body_count(), z_off / off.world().body_count(), 1e-4);
}

TEST(Sleep, GateOpeningWakesTheBedAndTheDischargeMatchesSleepOff) {
  const double gate = 1.2, end = 1.9;
  Solver on(small_bed(true, gate, end), 1);
  Solver off(small_bed(false, gate, end), 1);
  run_to(on, gate - 0.01), run_to(off, gate - 0.01);
  const double before = asleep_fraction(on.world());
  EXPECT_GT(before, 0.8);  // measured: 85 %
  // The gate moves from 1.2 s: the bodies on it wake at once, and the flow wakes the rest in turn.
  run_to(on, gate + 0.05), run_to(off, gate + 0.05);
  const double opening = asleep_fraction(on.world());
  EXPECT_LT(opening, before);
  run_to(on, end), run_to(off, end);
  expect_ledger_exact(on);
  const double kg_on = ng_to_kg(on.hopper_mass().discharged_ng),
               kg_off = ng_to_kg(off.hopper_mass().discharged_ng);
  std::cout << "asleep " << 100.0 * before << " % before the gate, " << 100.0 * opening << " % at +50 ms, "
            << 100.0 * asleep_fraction(on.world()) << " % at " << end << " s; discharged " << kg_on
            << " kg (sleep on) and " << kg_off << " kg (off)\n";
  ASSERT_GT(kg_off, 0.5);
  // Within 5 % of the fill: the seed-to-seed spread of a discharge this small is of that order.
  EXPECT_NEAR(kg_on, kg_off, 0.05 * 1.5);
}

TEST(Sleep, BallDroppedOnASleepingBedWakesItAndTheBedThenSettlesAsWithSleepOff) {
  // A ball thrown up from 0.9 m at 4 m/s lands on the bed at about 1.0 s, when most of it sleeps; the gate
  // stays shut.
  auto scene = [](bool sleep) {
    Scene s = small_bed(sleep, 5.0, 1.6);
    BodyInit ball = s.bodies.front();
    ball.position = Vec3(0.05, 0.02, 0.9);
    ball.velocity = Vec3(0.0, 0.0, 4.0);
    s.bodies.push_back(ball);
    return s;
  };
  Solver on(scene(true), 1);
  Solver off(scene(false), 1);
  const std::size_t ball = on.world().body_count() - 1;
  run_to(on, 0.95), run_to(off, 0.95);
  const double before = asleep_fraction(on.world());
  EXPECT_GT(before, 0.5);
  EXPECT_GT(on.world().position[ball].z(), 0.2);  // still in the air
  EXPECT_FALSE(on.world().asleep[ball]);
  run_to(on, 1.1), run_to(off, 1.1);
  const double after = asleep_fraction(on.world());
  EXPECT_LT(after, before);  // the impact woke the bodies around it
  run_to(on, 1.6), run_to(off, 1.6);
  const World& w = on.world();
  const World& v = off.world();
  ASSERT_EQ(w.body_count(), v.body_count());
  double z_on = 0.0, z_off = 0.0, bed_gap = 0.0;
  for (std::size_t i = 0; i < ball; ++i) {
    z_on += w.position[i].z(), z_off += v.position[i].z();
    bed_gap = std::max(bed_gap, (w.position[i] - v.position[i]).norm());
  }
  z_on /= static_cast<double>(ball), z_off /= static_cast<double>(ball);
  std::cout << "asleep " << 100.0 * before << " % before the impact, " << 100.0 * after << " % at 1.1 s, "
            << 100.0 * asleep_fraction(w) << " % at 1.6 s; ball at z = " << w.position[ball].z()
            << " m (sleep on), " << v.position[ball].z() << " m (off), "
            << 1e3 * (w.position[ball] - v.position[ball]).norm() << " mm apart; bed mean height " << z_on
            << " / " << z_off << " m, farthest bed body " << 1e3 * bed_gap
            << " mm from its place with sleep off\n";
  // Where a ball comes to rest on a granular bed is chaotic to about a diameter (the same bounce on a bed
  // differing by round-off goes elsewhere), so the comparison is statistical: the ball rests at the
  // height it rests at with sleep off within one diameter, and the bed's mean height agrees to 0.5 mm.
  EXPECT_NEAR(w.position[ball].z(), v.position[ball].z(), 0.025);
  EXPECT_NEAR(z_on, z_off, 5e-4);
  expect_ledger_exact(on);
}

// 0.1 kg of cubes (PS3, 35 bodies, one layer) in design 1.
Scene cube_layer(bool sleep, double gate_open, double end_time) {
  return test::design1(
      {"particles.shape=ps3", "fill.mass=0.1", "hopper.gate_open_start=" + std::to_string(gate_open),
       "hopper.gate_open_end=" + std::to_string(gate_open + 0.1), "time.end_time=" + std::to_string(end_time),
       std::string("world.sleep=") + (sleep ? "on" : "off")});
}

bool same_springs(const PointSprings& x, const PointSprings& y) {
  if (x.size() != y.size()) return false;
  for (std::size_t k = 0; k < x.size(); ++k)
    if (x[k].key != y[k].key || x[k].spring != y[k].spring) return false;
  return true;
}

TEST(Sleep, SleepingPolyhedraAreNotEvaluatedAndTheGateWakesThem) {
  const double gate = 0.5, end = 0.75;
  Solver on(cube_layer(true, gate, end), 1);
  Solver off(cube_layer(false, gate, end), 1);
  run_to(on, gate - 0.01), run_to(off, gate - 0.01);
  const World& w = on.world();
  const double before = asleep_fraction(w);
  EXPECT_GT(before, 0.5);
  // One step of the sleeping layer: a polyhedron pair of two sleeping cubes is not looked at (no
  // candidate counted, no plane search), and it keeps its plane and springs as they were; so does a
  // sleeping cube's wall history.
  const PairList<PolyhedronHistory>& pairs = w.contacts.polyhedron;
  std::size_t awake_pairs = 0, sleeping_pairs = 0;
  for (std::size_t p = 0; p < pairs.size(); ++p) {
    if (w.asleep[pairs.a[p]] && w.asleep[pairs.b[p]]) {
      ++sleeping_pairs;
    } else {
      ++awake_pairs;
    }
  }
  ASSERT_GT(sleeping_pairs, 0u);
  const PairList<PolyhedronHistory> pairs_before = pairs;
  const std::vector<WallHistory> walls_before = w.contacts.wall;
  const std::vector<std::uint8_t> asleep_before = w.asleep;
  const ContactWork work_before = on.polyhedron_pair_work();
  const auto rebuilds = on.profile().neighbour_rebuilds;
  on.step();
  ASSERT_EQ(on.profile().neighbour_rebuilds, rebuilds) << "the lists were rebuilt: pair indices changed";
  ASSERT_EQ(pairs.size(), pairs_before.size());
  EXPECT_LE(on.polyhedron_pair_work().candidates - work_before.candidates,
            static_cast<std::int64_t>(awake_pairs));
  for (std::size_t p = 0; p < pairs.size(); ++p) {
    if (!(asleep_before[pairs.a[p]] && asleep_before[pairs.b[p]])) continue;
    const PlaneHistory& x = pairs.history[p].plane;
    const PlaneHistory& y = pairs_before.history[p].plane;
    EXPECT_TRUE(x.valid == y.valid && x.warm.normal == y.warm.normal && x.warm.gap == y.warm.gap &&
                x.warm.feature == y.warm.feature)
        << "pair " << p;
    EXPECT_TRUE(same_springs(pairs.history[p].springs, pairs_before.history[p].springs)) << "pair " << p;
  }
  for (std::size_t i = 0; i < w.body_count(); ++i) {
    if (!asleep_before[i]) continue;
    EXPECT_TRUE(same_springs(w.contacts.wall[i].springs, walls_before[i].springs)) << "body " << i;
    const std::vector<WallPlane>& planes = w.contacts.wall[i].planes;
    const std::vector<WallPlane>& planes_before = walls_before[i].planes;
    ASSERT_EQ(planes.size(), planes_before.size()) << "body " << i;
    for (std::size_t k = 0; k < planes.size(); ++k)
      EXPECT_TRUE(planes[k].key == planes_before[k].key &&
                  planes[k].warm.normal == planes_before[k].warm.normal &&
                  planes[k].warm.gap == planes_before[k].warm.gap)
          << "body " << i << " wall plane " << k;
  }
  // The gate wakes the cubes on it, they drain as with sleep off, and the ledger stays exact.
  run_to(on, end), run_to(off, end);
  expect_ledger_exact(on);
  const double kg_on = ng_to_kg(on.hopper_mass().discharged_ng),
               kg_off = ng_to_kg(off.hopper_mass().discharged_ng);
  std::cout << "cubes: " << 100.0 * before << " % asleep before the gate, " << 100.0 * asleep_fraction(w)
            << " % at " << end << " s; " << sleeping_pairs << " of " << pairs_before.size()
            << " candidate pairs asleep; discharged " << kg_on << " kg (sleep on) and " << kg_off
            << " kg (off)\n";
  ASSERT_GT(kg_off, 0.02);
  // Within 5 % of the fill, as for the spheres above.
  EXPECT_NEAR(kg_on, kg_off, 0.05 * 0.1);
}

TEST(Sleep, KeysAreCheckedWithTheirNames) {
  EXPECT_THROW(
      {
        try {
          test::design1({"world.sleep_speed=0"});
        } catch (const InputError& e) {
          EXPECT_NE(std::string(e.what()).find("world.sleep_speed"), std::string::npos) << e.what();
          throw;
        }
      },
      InputError);
  EXPECT_THROW(test::design1({"world.sleep=maybe"}), InputError);
  const Scene s = test::design1({"world.sleep=on", "world.sleep_time=0.25"});
  EXPECT_TRUE(s.sleep.enabled);
  EXPECT_EQ(s.sleep.time, 0.25);
  EXPECT_FALSE(test::design1({}).sleep.enabled);
}

}  // namespace
}  // namespace polydem
