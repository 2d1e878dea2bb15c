// The same scene and seed give a bitwise-identical state for any thread count: contacts write their own
// slots and every body sums its contacts in a fixed order.
#include <gtest/gtest.h>

#include <iostream>
#include <string>

#include "test_scenes.hpp"

namespace polydem {
namespace {

std::uint64_t hash_after(const Scene& scene, int threads, std::int64_t steps) {
  Solver solver(scene, threads);
  for (std::int64_t k = 0; k < steps; ++k) solver.step();
  return solver.state_hash();
}

TEST(Determinism, HopperFillOneVersusTwoThreads) {
  // Fill, settle, open the gate and discharge: every stage and the body removal take part.
  const Scene scene = test::design1(test::small_hopper_overrides(0.5));
  const std::int64_t steps = 50000;
  const std::uint64_t one = hash_after(scene, 1, steps);
  const std::uint64_t two = hash_after(scene, 2, steps);
  EXPECT_EQ(one, two);
  // And the state really moved: a different seed gives a different hash.
  Scene other = test::design1({"fill.mass=1.5", "fill.seed=2"});
  EXPECT_NE(hash_after(other, 2, 100), hash_after(scene, 2, 100));
}

// Spheres, a cluster (CLS3: 10 sub-spheres) and a polyhedron (PS3, the cube) through fill, the moving gate,
// discharge and removal, at 1, 2, 3 and 8 threads (more threads than cores included): one hash per shape.
// 0.15 kg over the orifice with the gate opening at 20-50 ms, so by 0.18 s (the 19 spheres: 0.25 s) bodies
// have left and reached the sink; every pair kind of the shape and its wall kernel take part.
TEST(Determinism, ThreadSweepOneTwoThreeEightThroughDischarge) {
  for (const std::string shape : {"sphere", "cls3", "ps3"}) {
    const double end_time = shape == "sphere" ? 0.25 : 0.18;
    const Scene scene =
        test::design1({"particles.shape=" + shape, "fill.mass=0.15", "hopper.gate_open_start=0.02",
                       "hopper.gate_open_end=0.05", "time.end_time=" + std::to_string(end_time)});
    const auto steps = static_cast<std::int64_t>(std::llround(end_time / scene.time_step));
    std::uint64_t reference = 0;
    for (int threads : {1, 2, 3, 8}) {
      Solver solver(scene, threads);
      for (std::int64_t k = 0; k < steps; ++k) solver.step();
      const World& w = solver.world();
      EXPECT_GT(w.discharged_count, 0) << shape;
      EXPECT_GT(w.removed_count, 0) << shape;
      if (threads == 1) {
        reference = solver.state_hash();
        std::cout << shape << ": " << w.body_count() << " bodies left, " << w.discharged_count
                  << " discharged, " << w.removed_count << " removed\n";
      } else {
        EXPECT_EQ(solver.state_hash(), reference) << shape << " at " << threads << " threads";
      }
    }
  }
}

// With world.sleep on (sleep.hpp), spheres, CLS3 and cubes: the fill settles and falls asleep, the gate wakes
// it, bodies discharge and are removed; the sleep state is part of the hash. Thresholds coarse enough that
// the 0.15 kg fill sleeps before the gate opens at 0.12 s.
TEST(Determinism, ThreadSweepWithSleepThroughGateAndDischarge) {
  for (const std::string shape : {"sphere", "cls3", "ps3"}) {
    const Scene scene =
        test::design1({"particles.shape=" + shape, "fill.mass=0.15", "world.sleep=on",
                       "world.sleep_speed=0.05", "world.sleep_time=0.01", "hopper.gate_open_start=0.12",
                       "hopper.gate_open_end=0.15", "time.end_time=0.3"});
    const auto steps = static_cast<std::int64_t>(std::llround(0.3 / scene.time_step));
    std::uint64_t reference = 0;
    for (int threads : {1, 2, 3, 8}) {
      Solver solver(scene, threads);
      for (std::int64_t k = 0; k < steps; ++k) solver.step();
      const World& w = solver.world();
      EXPECT_GT(solver.profile().asleep_body_steps, 0) << shape;
      EXPECT_GT(w.removed_count, 0) << shape;
      if (threads == 1) {
        reference = solver.state_hash();
        std::cout << shape << ": " << 100.0 * solver.profile().asleep_body_steps / solver.profile().body_steps
                  << " % of body-steps asleep, " << w.removed_count << " removed\n";
      } else {
        EXPECT_EQ(solver.state_hash(), reference) << shape << " at " << threads << " threads";
      }
    }
  }
}

}  // namespace
}  // namespace polydem
