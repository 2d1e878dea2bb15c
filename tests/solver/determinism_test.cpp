// The same scene and seed give a bitwise-identical state for any thread count: contacts write their own
// slots and every body sums its contacts in a fixed order.
#include <gtest/gtest.h>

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

}  // namespace
}  // namespace polydem
