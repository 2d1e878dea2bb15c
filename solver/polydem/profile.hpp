// Wall-clock time per stage of Solver::step(), one named field each (no string-keyed timers).
#pragma once

#include <chrono>
#include <string>

namespace polydem {

struct StageProfile {
  double kick_drift = 0.0;  // s
  double walls = 0.0;
  double elements = 0.0;  // contact-sphere and vertex poses (pose_clusters, pose_polyhedra)
  double sink = 0.0;
  double neighbours = 0.0;
  double sphere_sphere = 0.0;
  double multi_sphere = 0.0;  // pairs with a cluster
  double polyhedron = 0.0;    // polyhedron pairs (common plane and contact points)
  double sphere_polyhedron = 0.0;
  double sphere_wall = 0.0;
  double polyhedron_wall = 0.0;
  double gather = 0.0;
  double kick = 0.0;
  double probe = 0.0;
  double output = 0.0;  // frame and record writing, filled in by the run driver
  double sleep = 0.0;   // the sleep update (world.sleep = on)
  long long neighbour_rebuilds = 0;
  long long body_steps = 0;              // sum over steps of the live body count
  long long asleep_body_steps = 0;       // of which asleep (world.sleep = on)
  long long posed_polyhedron_steps = 0;  // sum over steps of the polyhedra posed (body_pose.hpp)

  double total() const {
    return kick_drift + walls + elements + sink + neighbours + sphere_sphere + multi_sphere + polyhedron +
           sphere_polyhedron + sphere_wall + polyhedron_wall + gather + kick + probe + output + sleep;
  }
  // One line per stage with seconds and share of the total.
  std::string table() const;
  // {"kick_drift": s, ...}
  std::string json() const;
};

// Adds the time between construction and destruction to a profile field.
class StageTimer {
 public:
  explicit StageTimer(double& field) : field_(field), start_(std::chrono::steady_clock::now()) {}
  ~StageTimer() {
    field_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }
  StageTimer(const StageTimer&) = delete;
  StageTimer& operator=(const StageTimer&) = delete;

 private:
  double& field_;
  std::chrono::steady_clock::time_point start_;
};

}  // namespace polydem
