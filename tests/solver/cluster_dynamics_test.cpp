// Clusters in motion: the rigid-body rotation, the averaged contact forces of eqs. 3-4, and the identity
// of a single-sphere cluster with a sphere.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

#include "polydem/integrator.hpp"
#include "polydem/random.hpp"
#include "test_scenes.hpp"

namespace polydem {
namespace {

// A cluster template with given mass properties (the tests here check dynamics, not mass properties).
ShapeTemplate cluster(std::vector<Vec3> centers, std::vector<double> radii, double mass,
                      const Vec3& inertia) {
  return make_cluster_template("cluster", std::move(centers), std::move(radii), 950.0, mass, inertia);
}

TEST(ClusterDynamics, SingleSphereClusterDropsBitwiseLikeASphere) {
  auto drop = [](bool as_cluster) {
    Scene s = test::sphere_scene();
    if (as_cluster) {
      const ShapeTemplate& sphere = s.templates[0];
      s.templates[0] = cluster({Vec3::Zero()}, {sphere.radius}, sphere.mass, sphere.principal_inertia);
      EXPECT_EQ(s.templates[0].kind, ShapeKind::kCluster);
    }
    s.walls.push_back(test::plane_wall(Vec3::Zero(), Vec3::UnitZ(), 0.2));
    // Oblique, spinning drop onto the floor, then two more bodies to exercise pair contacts too.
    test::add_sphere(s, Vec3(0.01, 0.02, 0.05), Vec3(0.3, -0.1, -0.5), Vec3(1.0, 2.0, -3.0));
    test::add_sphere(s, Vec3(0.05, 0.02, 0.08), Vec3(-0.2, 0.0, -1.0));
    test::add_sphere(s, Vec3(0.03, 0.03, 0.2), Vec3(0.0, 0.0, -0.2));
    Solver solver(s, 1);
    for (int k = 0; k < 30000; ++k) solver.step();
    EXPECT_GT(solver.profile().neighbour_rebuilds, 2);
    return solver.state_hash();
  };
  EXPECT_EQ(drop(false), drop(true));
}

TEST(ClusterDynamics, TorqueFreeRotationConservesEnergyAndMomentumAndFlips) {
  // Principal moments 1 : 2 : 3; spin about the intermediate axis with a 1 % perturbation.
  const Vec3 inertia(1e-6, 2e-6, 3e-6);
  Scene s = test::sphere_scene();
  s.gravity = Vec3::Zero();
  s.allow_coarse_step = true;  // no contacts in this scene
  s.time_step = 1e-4;
  s.templates[0] = cluster({Vec3(0.01, 0, 0), Vec3(-0.01, 0.005, 0)}, {0.005, 0.006}, 0.01, inertia);
  const Quat q0(Eigen::AngleAxisd(0.3, Vec3(1, 2, 3).normalized()));
  test::add_sphere(s, Vec3::Zero(), Vec3::Zero(), q0 * Vec3(0.1, 10.0, 0.1));
  s.bodies[0].orientation = q0;
  Solver solver(s, 1);
  const World& w = solver.world();
  const double e0 = solver.kinetic_energy();
  const Vec3 l0 = w.angular_momentum[0];
  double worst_e = 0, worst_l = 0;
  bool flipped = false;
  const double start_sign = (w.orientation[0].conjugate() * w.angular_velocity[0]).y();
  for (int k = 0; k < 30000; ++k) {
    solver.step();
    worst_e = std::max(worst_e, std::abs(solver.kinetic_energy() - e0) / e0);
    worst_l = std::max(worst_l, (w.angular_momentum[0] - l0).norm() / l0.norm());
    const double body_y = (w.orientation[0].conjugate() * w.angular_velocity[0]).y();
    flipped = flipped || body_y * start_sign < 0.0;
  }
  std::cout << "torque-free: max |dE|/E = " << worst_e << ", max |dL|/|L| = " << worst_l << "\n";
  EXPECT_LT(worst_e, 1e-6);
  EXPECT_LT(worst_l, 1e-6);
  EXPECT_TRUE(flipped) << "the intermediate-axis instability did not appear";
  // The same spin about the largest axis is stable: it never flips.
  s.bodies[0].angular_velocity = q0 * Vec3(0.1, 0.1, 10.0);
  Solver stable(s, 1);
  const double z0 = (q0.conjugate() * stable.world().angular_velocity[0]).z();
  for (int k = 0; k < 30000; ++k) {
    stable.step();
    EXPECT_GT((stable.world().orientation[0].conjugate() * stable.world().angular_velocity[0]).z() * z0, 0.0);
  }
}

// A flat 2 x 2 cluster lying on the floor touches it with four sub-spheres.
Scene flat_cluster_on_floor(MultiContact mode) {
  Scene s = test::sphere_scene();
  const double r = 0.005, h = 0.006;
  const double m = 4.0 * 950.0 * 4.0 / 3.0 * kPi * r * r * r;
  const Vec3 inertia(m * (h * h + 0.4 * r * r), m * (h * h + 0.4 * r * r), m * (2 * h * h + 0.4 * r * r));
  s.templates[0] =
      cluster({Vec3(h, h, 0), Vec3(-h, h, 0), Vec3(h, -h, 0), Vec3(-h, -h, 0)}, {r, r, r, r}, m, inertia);
  s.multi_contact = mode;
  s.time_step = 2e-6;
  s.walls.push_back(test::plane_wall(Vec3(0.03, 0.01, 0), Vec3::UnitZ(), 0.2));
  test::add_sphere(s, Vec3(0, 0, r + 1e-4));
  return s;
}

double settle_overlap(const Scene& s) {
  Solver solver(s, 1);
  for (int k = 0; k < 100000; ++k) solver.step();
  const World& w = solver.world();
  EXPECT_LT(w.velocity[0].norm(), 1e-6);
  EXPECT_LT(w.angular_velocity[0].norm(), 1e-4);
  EXPECT_NEAR(w.contact_force[0].z(), w.mass[0] * 9.81, 1e-6 * w.mass[0] * 9.81);
  return s.templates[0].sphere_radii[0] - w.position[0].z();
}

TEST(ClusterDynamics, RestingClusterMeanForceBalancesGravity) {
  const Scene s = flat_cluster_on_floor(MultiContact::kMean);
  const double expected = s.templates[0].mass * 9.81 / s.particle_wall.normal_stiffness;
  const double overlap = settle_overlap(s);
  EXPECT_NEAR(overlap, expected, 0.01 * expected);
}

TEST(ClusterDynamics, RestingClusterSummedForceSharesTheLoad) {
  const Scene s = flat_cluster_on_floor(MultiContact::kSum);
  const double expected = s.templates[0].mass * 9.81 / (4.0 * s.particle_wall.normal_stiffness);
  const double overlap = settle_overlap(s);
  EXPECT_NEAR(overlap, expected, 0.01 * expected);
}

TEST(ClusterDynamics, MixedSceneSphereRestsOnCluster) {
  // A sphere (template 1) comes to rest on a flat cluster (template 0) lying on the floor: the floor
  // carries both weights, through the cluster, and the sphere sits on the cluster's sub-spheres.
  Scene s = flat_cluster_on_floor(MultiContact::kMean);
  s.templates.push_back(make_sphere_template("sphere", 0.005, 950.0));
  BodyInit sphere;
  sphere.template_index = 1;
  sphere.position = Vec3(0.0, 0.0, 0.005 + 0.0105);
  s.bodies.push_back(sphere);
  Solver solver(s, 2);
  for (int k = 0; k < 100000; ++k) solver.step();
  const World& w = solver.world();
  const double g = 9.81;
  EXPECT_LT(w.velocity[1].norm(), 1e-6);
  EXPECT_NEAR(w.contact_force[1].z(), w.mass[1] * g, 1e-6 * w.mass[1] * g);
  // Cluster: floor pushes up with (m_c + m_s) g, the sphere pushes down with m_s g.
  EXPECT_NEAR(w.contact_force[0].z(), w.mass[0] * g, 1e-6 * w.mass[0] * g);
  EXPECT_EQ(w.contacts.cluster.size(), 1u);
  EXPECT_GT(w.contacts.cluster.history[0].size(), 0u);
  EXPECT_GT(w.position[1].z(), w.position[0].z());
}

TEST(ClusterDynamics, DumbbellOverAnEdgeTipsTheRightWay) {
  // Platform x in [-0.1, 0]; the dumbbell's centre of mass is beyond the edge at x = 0, so after the
  // -x sphere lands on the platform the +x end goes down: positive rotation about y.
  Scene s = test::sphere_scene();
  const double r = 0.006;
  const double m = 2.0 * 950.0 * 4.0 / 3.0 * kPi * r * r * r;
  const double a = 0.015;  // half distance between the sphere centres
  s.templates[0] = cluster({Vec3(-a, 0, 0), Vec3(a, 0, 0)}, {r, r}, m,
                           Vec3(0.4 * m * r * r, m * a * a + 0.4 * m * r * r, m * a * a + 0.4 * m * r * r));
  s.walls.push_back(build_wall("platform", {{-0.1, -0.05, 0}, {0, -0.05, 0}, {0, 0.05, 0}, {-0.1, 0.05, 0}},
                               {{0, 1, 2}, {0, 2, 3}}, "test"));
  s.time_step = 1e-6;
  test::add_sphere(s, Vec3(0.005, 0, r + 0.002));
  Solver solver(s, 1);
  for (int k = 0; k < 50000; ++k) solver.step();  // 50 ms: landed and tipping
  EXPECT_GT(solver.world().angular_velocity[0].y(), 1.0);
  EXPECT_LT(solver.world().position[0].z(), r);
}

double worst_energy_gain(MultiContact mode) {
  SplitMix64 rng(11);
  double worst = -1.0;
  for (int trial = 0; trial < 40; ++trial) {
    Scene s = test::sphere_scene();
    s.multi_contact = mode;
    s.gravity = Vec3::Zero();
    s.particle_particle.restitution = 1.0;
    s.particle_particle.friction = 0.0;
    const double r = 0.005;
    const double m = 3.0 * 950.0 * 4.0 / 3.0 * kPi * r * r * r;
    s.templates[0] = cluster({Vec3(0.008, 0, 0), Vec3(-0.004, 0.006, 0), Vec3(-0.004, -0.006, 0.003)},
                             {r, r, r}, m, Vec3(1.2e-8, 1.5e-8, 2.4e-8));
    s.time_step = 2e-6;
    for (int k = 0; k < 2; ++k) {
      const double side = k == 0 ? -1.0 : 1.0;
      test::add_sphere(s, Vec3(side * 0.02, rng.uniform(-0.004, 0.004), rng.uniform(-0.004, 0.004)),
                       Vec3(-side * 0.5, 0, 0), three_draws<Vec3>([&] { return rng.uniform(-20, 20); }));
      s.bodies.back().orientation = Quat(Eigen::AngleAxisd(
          rng.uniform(0, 2 * kPi), three_draws<Vec3>([&] { return rng.uniform(-1, 1); }).normalized()));
    }
    Solver solver(s, 1);
    const double e0 = solver.kinetic_energy();
    for (int k = 0; k < 40000; ++k) solver.step();  // 80 ms: approach, collide, separate
    EXPECT_EQ(
        solver.world().contacts.cluster.size() > 0 ? solver.world().contacts.cluster.history[0].size() : 0,
        0u)
        << "still in contact, trial " << trial;
    worst = std::max(worst, (solver.kinetic_energy() - e0) / e0);
  }
  return worst;
}

// With summed contact forces every sub-sphere contact is a conservative spring, so 40 random elastic,
// frictionless cluster-cluster collisions end with the energy they started with (to the integration
// error at this time step).
TEST(ClusterDynamics, ElasticFrictionlessCollisionsGainNoEnergyWithSummedForces) {
  const double sum = worst_energy_gain(MultiContact::kSum);
  std::cout << "elastic cluster collisions, summed forces: largest relative energy change " << sum << "\n";
  EXPECT_LT(sum, 1e-3);
}

// The mean of eqs. 3-4 is not the gradient of a potential: when the number of contact points changes
// during a collision the pair can gain energy. Measured, not hidden: of the same 40 collisions, those
// with one contact point at a time conserve energy exactly as with summation, and the mode differs
// only in the others (see solver/DESIGN.md).
TEST(ClusterDynamics, MeanForcesDifferFromSummedOnlyWithSeveralContactPoints) {
  const double mean = worst_energy_gain(MultiContact::kMean);
  std::cout << "elastic cluster collisions, mean forces (eqs. 3-4): largest relative energy change " << mean
            << "\n";
  EXPECT_GT(mean, 1e-3);  // the effect is real for this set; if it vanishes, the averaging changed
}

}  // namespace
}  // namespace polydem
