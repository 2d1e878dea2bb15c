// The polyhedron pose stage poses only the bodies a kernel will read (body_pose.hpp): those with a
// candidate pair or a wall triangle in reach. A cube in free fall far from everything is never posed, a
// cube falling onto another is posed from the step its pair enters the neighbour lists, and whatever is
// cached for a body that is not stale is exactly the pose of its current position and orientation.
#include <gtest/gtest.h>

#include <iostream>
#include <vector>

#include "polydem/body_pose.hpp"
#include "polyhedron_scenes.hpp"

namespace polydem {
namespace {

bool in_reach(const NeighbourLists& lists, std::size_t i) {
  return lists.pair_offset[i + 1] > lists.pair_offset[i] || lists.wall_offset[i + 1] > lists.wall_offset[i];
}

// A floor under cube 0 (resting on it) and cube 1 (dropped onto cube 0 from 0.15 m above), and cube 2
// falling beside the floor, 0.3 m from anything.
Scene drop_scene(bool sleep) {
  Scene s = test::polyhedron_scene();
  s.walls.push_back(test::plane_wall(Vec3::Zero(), Vec3::UnitZ(), 0.05));
  test::add_polyhedron(s, 0, Vec3::Zero());
  s.bodies[0].position.z() = 1e-5 - test::lowest_along(s, s.bodies[0], Vec3::UnitZ());
  test::add_polyhedron(s, 0, Vec3(0.002, -0.001, 0.15));
  test::add_polyhedron(s, 0, Vec3(0.35, 0.0, 0.3));
  test::set_steps_per_contact(s, 50);
  s.end_time = 0.5;
  s.sleep.enabled = sleep;
  return s;
}

// Body i's vertices posed from scratch at its current position and orientation.
std::vector<Vec3> posed_afresh(const World& w, const ShapeTemplate& t, std::size_t i) {
  World one;
  one.position = {w.position[i]};
  one.orientation = {w.orientation[i]};
  one.vertex_stale = {1};
  std::vector<Vec3> scratch;
  const std::span<const Vec3> v = current_vertices(one, t, 0, scratch);
  return {v.begin(), v.end()};
}

// Zero gravity, sleep on: cube 0 drifts at 2 mm/s (below the sleep speed) out of reach, so it is not
// posed while it drifts, and falls asleep where it stopped; cube 1 then comes at it at 0.1 m/s, and its
// pair must read cube 0 where it sleeps, not where it was last posed.
Scene drift_scene() {
  Scene s = test::polyhedron_scene();
  s.gravity = Vec3::Zero();
  test::add_polyhedron(s, 0, Vec3::Zero(), Quat::Identity(), Vec3(0.002, 0, 0));
  test::add_polyhedron(s, 0, Vec3(0.08, 0.003, 0), Quat::Identity(), Vec3(-0.1, 0, 0));
  test::set_steps_per_contact(s, 50);
  s.end_time = 0.75;
  s.sleep.enabled = true;
  return s;
}

struct PoseLog {
  long long stale_steps_far = 0;       // steps body 2 was stale
  long long stale_steps_drop = 0;      // steps body 1 was stale
  bool reached_stale_sleeper = false;  // body 0 came into reach while asleep with stale vertices
  long long posed = 0;                 // the solver's count of polyhedron poses
  long long steps = 0;
  bool touched = false;
};

// Checks the pose invariant after every step and logs what was posed.
void run_and_check(Scene scene, PoseLog& log) {
  Solver solver(std::move(scene), 1);
  const Scene& s = solver.scene();
  std::vector<Vec3> unused;  // current_vertices of a body that is not stale reads the cache
  while (solver.world().time < s.end_time - 0.5 * s.time_step) {
    const bool stale_sleeper = solver.world().asleep[0] && solver.world().vertex_stale[0];
    solver.step();
    log.reached_stale_sleeper |= stale_sleeper && in_reach(solver.neighbour_lists(), 0);
    const World& w = solver.world();
    const NeighbourLists& lists = solver.neighbour_lists();
    for (std::size_t i = 0; i < w.body_count(); ++i) {
      // Stale exactly when out of reach: a body in reach is posed (or asleep and posed since it last
      // moved), a body out of reach is not.
      ASSERT_EQ(w.vertex_stale[i] != 0, !in_reach(lists, i)) << "body " << i << " at t = " << w.time;
      if (w.vertex_stale[i]) continue;
      const std::vector<Vec3> expected = posed_afresh(w, s.templates[0], i);
      const std::span<const Vec3> cached = current_vertices(w, s.templates[0], i, unused);
      ASSERT_EQ(cached.size(), expected.size());
      for (std::size_t k = 0; k < expected.size(); ++k)
        ASSERT_TRUE(cached[k] == expected[k]) << "body " << i << " vertex " << k << " at t = " << w.time;
    }
    if (w.body_count() > 2 && w.vertex_stale[2]) ++log.stale_steps_far;
    if (w.vertex_stale[1]) ++log.stale_steps_drop;
    log.touched |= w.contacts.polyhedron.size() > 0 && w.contacts.polyhedron.history[0].plane.valid &&
                   w.contacts.polyhedron.history[0].plane.warm.gap < 0.0;
  }
  EXPECT_TRUE(log.touched) << "cube 1 never reached cube 0";
  if (s.sleep.enabled) {
    EXPECT_GT(solver.profile().asleep_body_steps, 0) << "nothing slept: the sleeping path is untested";
  }
  log.posed = solver.profile().posed_polyhedron_steps;
  log.steps = solver.world().step;
}

TEST(BodyPose, OnlyPolyhedraInReachArePosedAndTheCacheIsExact) {
  for (bool sleep : {false, true}) {
    SCOPED_TRACE(sleep ? "sleep on" : "sleep off");
    PoseLog log;
    run_and_check(drop_scene(sleep), log);
    if (HasFatalFailure()) return;
    std::cout << (sleep ? "sleep on: " : "sleep off: ") << log.steps << " steps, cube 1 stale for "
              << log.stale_steps_drop << ", cube 2 for " << log.stale_steps_far << "; " << log.posed
              << " poses of 3 bodies\n";
    // Cube 2 never comes near anything: stale after its first step, every step.
    EXPECT_GE(log.stale_steps_far, log.steps - 1);
    // Cube 1 falls ~0.12 m (0.15 s of the 0.5 s) before its pair with cube 0 enters the lists, and is
    // out of reach again while it bounces.
    EXPECT_GT(log.stale_steps_drop, log.steps / 4);
    // The stage's count: at most the bodies in reach at each evaluation (the first, then one per step).
    EXPECT_GT(log.posed, 0);
    EXPECT_LE(log.posed, 3 * (log.steps + 1) - log.stale_steps_far - log.stale_steps_drop);
  }
}

TEST(BodyPose, ASleepingBodyThatDriftedOutOfReachIsPosedWhenReached) {
  PoseLog log;
  run_and_check(drift_scene(), log);
  if (HasFatalFailure()) return;
  EXPECT_TRUE(log.reached_stale_sleeper) << "the case under test did not arise";
}

}  // namespace
}  // namespace polydem
