// Stress test (issue 10): thousands of seeded, near-degenerate cube-on-cube contacts built in code —
// parallel faces, edge on edge (crossing and nearly parallel) and vertex on vertex, each perturbed by
// rotations of 1e-12 to 1e-3 rad and overlapping by 1 to 100 um. Through the Solver's public API only:
// the pair must be found (a finite, non-zero, repulsive force on both bodies, over the first steps:
// no lost contact) and the stored common plane must be the best one. The exact best plane of two
// overlapping convex bodies is, by the separating-axis theorem, a face normal or an edge-edge cross
// product; the stored gap may fall short of it by at most 1e-3 of the overlap (a 0.1 % force error).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <sstream>

#include "polydem/body_pose.hpp"
#include "polyhedron_scenes.hpp"

namespace polydem {
namespace {

enum class Degeneracy { kParallelFaces, kEdgeOnEdge, kVertexOnVertex };

Quat turn(const Vec3& axis, double angle) {
  return Quat(Eigen::AngleAxisd(angle, axis.normalized()));
}

// A rotation by 10^U(-12, -3) rad about a random axis.
Quat tiny_turn(std::mt19937_64& rng) {
  std::normal_distribution<double> g;
  std::uniform_real_distribution<double> e(-12.0, -3.0);
  return turn(Vec3(g(rng), g(rng), g(rng)), std::pow(10.0, e(rng)));
}

// The largest gap over the separating-axis candidates of two posed copies of `shape` (m; < 0: overlap):
// for overlapping convex bodies the exact best common plane is among them.
double best_gap(const PolyhedronShape& shape, const Vec3* va, const Quat& qa, const Vec3* vb,
                const Quat& qb) {
  const int nv = shape.vertex_count();
  auto gap = [&](const Vec3& n) {
    double top_a = -1e300, low_b = 1e300;
    for (int k = 0; k < nv; ++k) {
      top_a = std::max(top_a, n.dot(va[k]));
      low_b = std::min(low_b, n.dot(vb[k]));
    }
    return low_b - top_a;
  };
  double best = -1e300;
  auto consider = [&](const Vec3& n) {
    if (n.norm() > 1e-300) best = std::max(best, gap(n.normalized()));
  };
  for (int f = 0; f < shape.face_count(); ++f) {
    consider(qa * shape.faces()[f].normal);
    consider(-(qb * shape.faces()[f].normal));
  }
  for (const PolyhedronEdge& ea : shape.edges()) {
    for (const PolyhedronEdge& eb : shape.edges()) {
      const Vec3 c = (va[ea.vertices[1]] - va[ea.vertices[0]]).cross(vb[eb.vertices[1]] - vb[eb.vertices[0]]);
      consider(c);
      consider(-c);
    }
  }
  return best;
}

double best_gap(const World& w, const ShapeTemplate& t) {
  std::vector<Vec3> scratch_a, scratch_b;
  return best_gap(*t.polyhedron, current_vertices(w, t, 0, scratch_a).data(), w.orientation[0],
                  current_vertices(w, t, 1, scratch_b).data(), w.orientation[1]);
}

// The same for bodies not yet in a solver.
double best_gap(const PolyhedronShape& shape, const BodyInit& a, const BodyInit& b) {
  std::vector<Vec3> va, vb;
  for (const Vec3& v : shape.vertices()) {
    va.push_back(a.position + a.orientation * v);
    vb.push_back(b.position + b.orientation * v);
  }
  return best_gap(shape, va.data(), a.orientation, vb.data(), b.orientation);
}

bool state_ok(const World& w) {
  for (std::size_t i = 0; i < w.body_count(); ++i) {
    if (!w.position[i].allFinite() || !w.velocity[i].allFinite() || !w.force[i].allFinite() ||
        !w.torque[i].allFinite() || !w.orientation[i].coeffs().allFinite())
      return false;
  }
  return true;
}

struct Failure {
  int count = 0;
  std::string first;
  void add(const std::string& what) {
    if (count++ == 0) first = what;
  }
};

// One seeded case: cube A below, cube B above it, overlapping it by `overlap`.
void run_case(Degeneracy kind, std::mt19937_64& rng, Failure& lost, Failure& plane, Failure& nan,
              double& worst_shortfall) {
  Scene s = test::polyhedron_scene();
  s.gravity = Vec3::Zero();
  test::set_steps_per_contact(s, 50.0);
  const double edge = test::cube_edge(s.templates[0]);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double overlap = std::pow(10.0, -6.0 + 2.0 * u(rng));
  const Vec3 diagonal = Vec3(1, 1, 1).normalized();
  Quat qa, qb;
  Vec3 lateral = Vec3::Zero();
  switch (kind) {
    case Degeneracy::kParallelFaces:
      qa = tiny_turn(rng);
      qb = tiny_turn(rng) * turn(Vec3::UnitZ(), 2.0 * kPi * u(rng));
      lateral = Vec3(edge * (u(rng) - 0.5), edge * (u(rng) - 0.5), 0.0);
      break;
    case Degeneracy::kEdgeOnEdge: {
      // Half the cases nearly parallel edges (crossing angle 1e-10 to 1e-2 rad), half any crossing.
      const double theta = u(rng) < 0.5 ? std::pow(10.0, -10.0 + 8.0 * u(rng)) : 0.5 * kPi * u(rng);
      qa = tiny_turn(rng) * turn(Vec3::UnitX(), 0.25 * kPi);
      qb = tiny_turn(rng) * turn(Vec3::UnitZ(), theta) * turn(Vec3::UnitX(), 0.25 * kPi);
      lateral = Vec3(0.3 * edge * (u(rng) - 0.5), 0.3 * edge * (u(rng) - 0.5), 0.0);
      break;
    }
    case Degeneracy::kVertexOnVertex: {
      const Quat up = Quat::FromTwoVectors(diagonal, Vec3::UnitZ());
      qa = tiny_turn(rng) * turn(Vec3::UnitZ(), 2.0 * kPi * u(rng)) * up;
      qb = tiny_turn(rng) * turn(Vec3::UnitZ(), 2.0 * kPi * u(rng)) *
           Quat::FromTwoVectors(diagonal, -Vec3::UnitZ());
      lateral = Vec3(u(rng) - 0.5, u(rng) - 0.5, 0.0) * std::pow(10.0, -12.0 + 8.0 * u(rng));
      break;
    }
  }
  test::add_polyhedron(s, 0, Vec3::Zero(), qa);
  test::add_polyhedron(s, 0, Vec3::Zero(), qb);
  const double top_a = -test::lowest_along(s, s.bodies[0], -Vec3::UnitZ());
  const double low_b = test::lowest_along(s, s.bodies[1], Vec3::UnitZ());
  s.bodies[1].position = lateral + Vec3(0.0, 0.0, top_a - low_b - overlap);
  // Lower or raise B until the exact overlap (along the best plane, not along z) is `overlap`: with a
  // sideways offset the extreme vertices need not face each other.
  // When the best plane is tilted, lowering B by dz closes it by dz n_z only, hence the iteration.
  for (int k = 0; k < 40; ++k)
    s.bodies[1].position.z() -= best_gap(*s.templates[0].polyhedron, s.bodies[0], s.bodies[1]) + overlap;

  Solver solver(s, 1);
  const std::string label = "case overlap " + std::to_string(overlap) + " m";
  for (int k = 0; k < 3; ++k) {
    const World& w = solver.world();
    if (!state_ok(w)) {
      nan.add(label);
      return;
    }
    const Vec3 fb = w.force[1];
    if (w.contacts.polyhedron.size() != 1 || !w.contacts.polyhedron.history[0].plane.valid ||
        !(fb.z() > 0.0) || !(w.force[0].z() < 0.0)) {
      std::ostringstream why;
      why << label << " at step " << k << ": pairs " << w.contacts.polyhedron.size() << ", plane "
          << (w.contacts.polyhedron.size() ? int(w.contacts.polyhedron.history[0].plane.valid) : -1)
          << ", force on B " << fb.transpose() << ", on A " << w.force[0].transpose() << ", best gap "
          << best_gap(w, s.templates[0]) << " m";
      lost.add(why.str());
      return;
    }
    const double exact = best_gap(w, s.templates[0]);
    const double stored = w.contacts.polyhedron.history[0].plane.warm.gap;
    const double shortfall = (exact - stored) / -exact;
    worst_shortfall = std::max(worst_shortfall, std::abs(shortfall));
    if (std::abs(shortfall) > 1e-3)
      plane.add(label + ": stored gap " + std::to_string(stored) + " m, best " + std::to_string(exact) +
                " m");
    solver.step();
  }
}

TEST(StressDegenerateContact, ThousandsOfNearDegenerateCubePairsKeepTheirContactAndBestPlane) {
  std::mt19937_64 rng(20261216);
  for (Degeneracy kind : {Degeneracy::kParallelFaces, Degeneracy::kEdgeOnEdge, Degeneracy::kVertexOnVertex}) {
    Failure lost, plane, nan;
    double worst = 0.0;
    const int cases = 700;
    for (int c = 0; c < cases; ++c) run_case(kind, rng, lost, plane, nan, worst);
    std::printf("degeneracy %d: %d cases, worst |stored - best gap| / overlap %.3g\n", static_cast<int>(kind),
                cases, worst);
    SCOPED_TRACE("degeneracy " + std::to_string(static_cast<int>(kind)) + ", worst gap shortfall / overlap " +
                 std::to_string(worst));
    EXPECT_EQ(nan.count, 0) << nan.first;
    EXPECT_EQ(lost.count, 0) << lost.first;
    EXPECT_EQ(plane.count, 0) << plane.first;
  }
}

}  // namespace
}  // namespace polydem
