// The pour (fill.hpp): bodies the lattice cannot hold enter in batches once the bed has settled below the
// insertion region. Checked: 15 kg of cubes load at the default spacing with the rest scheduled; a batch
// enters only into free space (no new body touches another or a wall), every batch is in before the gate
// opens, ids continue in order, the mass ledger counts poured bodies exactly, the result does not depend
// on the thread count, and a box that stays too full is a clear error rather than a silent short fill.
#include <gtest/gtest.h>

#include <algorithm>
#include <iostream>
#include <map>

#include "polydem/error.hpp"
#include "test_scenes.hpp"

namespace polydem {
namespace {

// A small box whose sparse lattice holds 111 of the 193 spheres; the rest enter in two batches.
std::vector<std::string> small_pour(double end_time) {
  return {"hopper.width=0.2",          "hopper.depth=0.1",
          "hopper.height=0.4",         "hopper.orifice_width=0.06",
          "hopper.orifice_depth=0.06", "fill.mass=1.5",
          "fill.spacing_factor=1.6",   "hopper.gate_open_start=0.7",
          "hopper.gate_open_end=0.8",  "time.end_time=" + std::to_string(end_time)};
}

// The step at which the `batches`-th batch of the pour entered, in a run of `scene` to `until` s; -1 if it
// did not by then.
std::int64_t step_when_entered(const Scene& scene, std::size_t batches, double until) {
  Solver solver(scene, 1);
  while (solver.world().next_insertion < batches && solver.world().time < until) solver.step();
  return solver.world().next_insertion >= batches ? solver.world().step : -1;
}

std::size_t scheduled(const Scene& s) {
  std::size_t n = s.bodies.size();
  for (const InsertionBatch& b : s.insertions) n += b.bodies.size();
  return n;
}

TEST(Pour, CubesAtFifteenKilogramsLoadWithTheDefaults) {
  const Scene s = test::design1({"particles.shape=ps3"});
  const double body_mass = s.templates.at(0).mass;
  EXPECT_EQ(scheduled(s), static_cast<std::size_t>(std::llround(15.0 / body_mass)));
  EXPECT_FALSE(s.insertions.empty());
  EXPECT_DOUBLE_EQ(s.insertion_deadline, 1.0);
  EXPECT_TRUE(std::any_of(s.notes.begin(), s.notes.end(),
                          [](const std::string& n) { return n.find("poured") != std::string::npos; }));
}

TEST(Pour, OffRefusesWhatTheLatticeCannotHold) {
  try {
    test::design1({"particles.shape=ps3", "fill.pour=off"});
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("fill.mass"), std::string::npos) << what;
    EXPECT_NE(what.find("fill.pour"), std::string::npos) << what;
  }
  EXPECT_THROW(test::design1({"fill.pour=sometimes"}), InputError);
  // A fill that could not sink below the insertion region even packed denser than any random packing is
  // refused when the scene loads, not seconds into the run.
  try {
    test::design1({"fill.mass=100"});
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("would not fit below its insertion region"), std::string::npos)
        << e.what();
  }
}

TEST(Pour, BatchesEnterFreeSpaceBeforeTheGateOpens) {
  const Scene scene = test::design1(small_pour(0.7));
  ASSERT_GE(scene.insertions.size(), 2u);
  const std::size_t total = scheduled(scene);
  const double deadline = scene.insertion_deadline;
  Solver solver(scene, 2);
  std::size_t seen = solver.world().body_count();
  int batches = 0;
  while (solver.world().time < deadline - 1e-9) {
    solver.step();
    const World& w = solver.world();
    EXPECT_EQ(w.body_count(), w.id.size());
    if (w.body_count() == seen) continue;
    ++batches;
    // Ids continue in array order, and every new sphere is clear of every other body.
    for (std::size_t i = 1; i < w.body_count(); ++i) ASSERT_EQ(w.id[i], w.id[i - 1] + 1);
    for (std::size_t i = seen; i < w.body_count(); ++i) {
      for (std::size_t j = 0; j < w.body_count(); ++j) {
        if (j == i) continue;
        EXPECT_GE((w.position[i] - w.position[j]).norm(), w.radius[i] + w.radius[j])
            << "body " << w.id[i] << " entered inside body " << w.id[j] << " at t = " << w.time;
      }
      EXPECT_EQ(w.velocity[i], Vec3::Zero());
    }
    seen = w.body_count();
    // The ledger counts a poured body from the moment it enters.
    const HopperMass m = solver.hopper_mass();
    EXPECT_EQ(m.in_hopper_ng + m.discharged_ng, w.initial_mass_ng);
  }
  EXPECT_EQ(batches, static_cast<int>(scene.insertions.size()));
  EXPECT_EQ(solver.world().body_count(), total);
}

TEST(Pour, SameStateForOneAndTwoThreads) {
  const Scene scene = test::design1(small_pour(0.5));
  Solver one(scene, 1), two(scene, 2);
  while (one.world().time < 0.5 - 1e-9) one.step(), two.step();
  EXPECT_GT(one.world().body_count(), scene.bodies.size());
  EXPECT_EQ(one.state_hash(), two.state_hash());
}

TEST(Pour, ABedThatStaysTooHighIsAnError) {
  // A lower box, filled so densely that the load-time volume bound passes but the settled bed stays
  // above the insertion region.
  std::vector<std::string> o = small_pour(0.75);
  o.push_back("hopper.height=0.25");
  o.push_back("fill.spacing_factor=1.1");
  o.push_back("fill.mass=1.6");
  const Scene scene = test::design1(o);
  ASSERT_FALSE(scene.insertions.empty());
  Solver solver(scene, 2);
  try {
    while (solver.world().time < 0.75) solver.step();
    FAIL() << "expected a SimulationError at the gate opening";
  } catch (const SimulationError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("not complete"), std::string::npos) << what;
    EXPECT_GE(solver.world().time, scene.insertion_deadline);
  }
}

// A batch that could enter only at the step the gate starts to open is late too: the bed record taken
// there must describe the whole fill. The same scene with its deadline moved onto the step at which its
// last batch entered (the run up to there is the same) must fail at that step instead of pouring.
TEST(Pour, ABatchThatCouldEnterOnlyAtTheGateOpeningIsAnError) {
  Scene scene = test::design1(small_pour(0.7));
  ASSERT_GE(scene.insertions.size(), 2u);
  const std::int64_t last_entry = step_when_entered(scene, scene.insertions.size(), 0.7);
  ASSERT_GT(last_entry, 0) << "the pour did not finish by 0.7 s";
  const double entered = static_cast<double>(last_entry) * scene.time_step;  // the solver's t = step dt
  scene.insertion_deadline = entered;
  Solver solver(scene, 1);
  try {
    while (solver.world().time < 0.7) solver.step();
    FAIL() << "expected a SimulationError at t = " << entered << " s";
  } catch (const SimulationError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("not complete"), std::string::npos) << what;
    EXPECT_NE(what.find("only now"), std::string::npos) << what;
    EXPECT_NEAR(solver.world().time, entered, 0.5 * scene.time_step);
    EXPECT_EQ(solver.world().next_insertion, scene.insertions.size() - 1);
  }
}

// The forces evaluated again when a batch enters are at the time of the step's own evaluation, so the
// standing contacts' tangential springs must stay as that evaluation left them, not take a second step's
// displacement. The same scene without its pour is the same run up to that step, and its springs are the
// step's own. A sticking contact's spring must come out of the pour step bit for bit (to rounding); a
// sliding one may only be re-capped (same direction, no longer), since the second evaluation sees the
// step's full velocities in the normal damping, and so another Coulomb limit.
TEST(Pour, ABatchEnteringLeavesTheStandingSpringsAsTheStepLeftThem) {
  const Scene poured = test::design1(small_pour(0.7));
  Scene unpoured = poured;
  unpoured.insertions.clear();
  const std::int64_t entry = step_when_entered(poured, 1, 0.7);
  ASSERT_GT(entry, 0) << "no batch entered by 0.7 s";
  using Springs = std::map<std::pair<BodyId, BodyId>, Vec3>;
  auto springs = [](const Solver& solver) {
    const World& w = solver.world();
    const PairList<Vec3>& pairs = w.contacts.sphere_sphere;
    Springs out;
    for (std::size_t p = 0; p < pairs.size(); ++p)
      if (!pairs.history[p].isZero(0.0))
        out[std::minmax(w.id[pairs.a[p]], w.id[pairs.b[p]])] = pairs.history[p];
    return out;
  };
  Solver with_pour(poured, 1), without(unpoured, 1);
  while (without.world().step < entry) without.step(), with_pour.step();
  ASSERT_EQ(with_pour.world().next_insertion, 1u);
  const Springs step_own = springs(without), after_pour = springs(with_pour);
  std::size_t held = 0, recapped = 0;
  for (const auto& [key, s] : step_own) {
    const auto now = after_pour.find(key);
    ASSERT_NE(now, after_pour.end()) << "the contact " << key.first << "-" << key.second
                                     << " lost its spring";
    const Vec3& p = now->second;
    if ((p - s).norm() <= 1e-12 * s.norm()) {
      ++held;
    } else {
      EXPECT_LE(p.norm(), s.norm() * (1.0 + 1e-12)) << key.first << "-" << key.second;
      EXPECT_LE(p.cross(s).norm(), 1e-9 * s.squaredNorm()) << key.first << "-" << key.second;
      ++recapped;
    }
  }
  std::cout << step_own.size() << " standing contacts: " << held << " held, " << recapped << " re-capped\n";
  EXPECT_GE(held, 5u);
}

}  // namespace
}  // namespace polydem
