// Polyhedra in motion (Hoehner et al. 2012, 3): the paper's Fig. 5 with contact points #1 and #2, a cube
// resting and sliding on walls, elastic impacts of every feature kind, and spheres against cubes.
//
// Every body is the PS3 cube of meshes/cube.obj (edge e = 14.43 mm, rho = 950 kg/m^3, m = 2.857 g) with
// k_n = 1e5 N/m unless stated; "heavy" cubes (rho x 1000) stand in for fixed supports, since the solver has
// no fixed bodies. Time steps are t_c / 50 of the scene's shortest contact (rotational stiffness
// included), which the equilibria below need to be free of step-size effects.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>

#include "polydem/body_pose.hpp"
#include "polyhedron_scenes.hpp"

namespace polydem {
namespace {

constexpr double kG = 9.81;
constexpr double kDeg = kPi / 180.0;

// Lowest vertex of body i along `axis` (m): the clearance of a cube above a plane through the origin.
double lowest_vertex(const Solver& solver, std::size_t i, const Vec3& axis) {
  const World& w = solver.world();
  std::vector<Vec3> scratch;
  double low = std::numeric_limits<double>::infinity();
  for (const Vec3& x : current_vertices(w, solver.scene().templates[w.template_index[i]], i, scratch))
    low = std::min(low, axis.dot(x));
  return low;
}

// ---------------------------------------------------------------------------------------------------
// Fig. 5: a cube standing with its centre of mass beyond the edge of the cube below.

struct TipResult {
  double angle;           // rad, turned since the start
  double spin_y;          // rad/s, about the lower cube's edge direction
  double predicted_time;  // s, rigid tipping to 5 degrees about the edge under gravity alone
};

// The lower cube is heavy and rests on the floor (at its equilibrium depth); the upper cube's centre is
// 0.6 e beyond the lower one's in x, faces parallel, so its centre of mass is 0.1 e past the edge
// x = e / 2 and it is supported on the strip x in [0.1 e, 0.5 e] of its bottom face.
TipResult stand_over_edge(ContactPointMethod method, double end_time) {
  Scene s = test::polyhedron_scene(method);
  const int heavy = test::add_template(s, make_polyhedron_template("heavy cube", test::cube_shape(), 950e3));
  // Off-centre floor: the heavy cube is well inside one triangle.
  s.walls.push_back(test::plane_wall(Vec3(0.05, 0.05, 0), Vec3::UnitZ(), 0.1));
  const double e = test::cube_edge(s.templates[0]);
  const double m = s.templates[0].mass, big = s.templates[heavy].mass;
  const double k = s.particle_wall.normal_stiffness;
  const double lower_z = e / 2 - (big + m) * kG / k;
  const double upper_z = lower_z + e - m * kG / s.particle_particle.normal_stiffness;
  test::add_polyhedron(s, heavy, Vec3(0, 0, lower_z));
  test::add_polyhedron(s, 0, Vec3(0.6 * e, 0, upper_z));
  test::set_steps_per_contact(s, 50);
  Solver solver(s, 1);
  const World& w = solver.world();
  const Quat start = w.orientation[1];
  const long long steps = std::llround(end_time / s.time_step);
  for (long long n = 0; n < steps; ++n) solver.step();
  // Rigid tipping about the edge: lever d = 0.1 e, pivot inertia m e^2 / 6 + m (d^2 + (e/2)^2); the
  // lever grows as the cube turns, so theta(t) >= alpha t^2 / 2 and the time below is an upper bound.
  const double d = 0.1 * e;
  const double alpha = m * kG * d / (m * e * e / 6.0 + m * (d * d + e * e / 4.0));
  return {test::rotation_angle(w.orientation[1], start), w.angular_velocity[1].y(),
          std::sqrt(2.0 * 5.0 * kDeg / alpha)};
}

// Approach #2 places the force at the centroid of the true contact patch, under the supported strip,
// so the cube tips about the edge. Rigid tipping reaches 5 degrees in t5 = 33 ms; we allow 1.5 t5 for
// the start (the contact settles from its initial overlap) and expect more than 5 degrees by then.
TEST(PolyhedronFig5, ApproachTwoTipsOverTheEdge) {
  const double t5 = stand_over_edge(ContactPointMethod::kInsideVerticesAndEdgeCrossings, 0.0).predicted_time;
  const TipResult r = stand_over_edge(ContactPointMethod::kInsideVerticesAndEdgeCrossings, 1.5 * t5);
  std::cout << "Fig. 5, approach #2: turned " << r.angle / kDeg << " deg in " << 1.5 * t5 * 1e3
            << " ms (rigid tipping: 5 deg at " << t5 * 1e3 << " ms), spin about y " << r.spin_y << " rad/s\n";
  EXPECT_GT(r.angle, 5.0 * kDeg);
  EXPECT_GT(r.spin_y, 0.0);  // towards +x, over the edge
}

// Approach #1 applies the force at the upper cube's own four bottom vertices, two of them in mid-air; their
// moments cancel and the cube stays level (the paper's failure). Bound: 0.05 degrees over the same time,
// a hundredth of what approach #2 turns.
TEST(PolyhedronFig5, ApproachOneStaysLevel) {
  const double t5 = stand_over_edge(ContactPointMethod::kPenetratingVertices, 0.0).predicted_time;
  const TipResult r = stand_over_edge(ContactPointMethod::kPenetratingVertices, 1.5 * t5);
  std::cout << "Fig. 5, approach #1: turned " << r.angle / kDeg << " deg in " << 1.5 * t5 * 1e3 << " ms\n";
  EXPECT_LT(r.angle, 0.05 * kDeg);
}

// ---------------------------------------------------------------------------------------------------
// A cube resting face-down on the floor.

struct Rest {
  double overlap;       // m, e/2 - z after settling
  double expected;      // m, m g / k_n
  double drift;         // m, centre displacement over the watch
  double max_speed;     // m/s over the watch
  double max_spin;      // rad/s over the watch: rocking, |omega_x, omega_y|
  double max_yaw;       // rad/s over the watch: |omega_z|, twisting on the face
  double energy_first;  // J, largest kinetic energy in the first tenth of the watch
  double energy_last;   // J, largest kinetic energy in the last tenth
  double end_overlap;   // m, at the end of the watch
};

// Dropped from 0.1 mm (lowest corner), settled for `settle` (the vertical mode decays as exp(-670/s t) at
// e = 0.7), then watched for 1e5 steps.
Rest rest_on_floor(ContactPointMethod method, const Vec3& floor_centre, const Quat& turn,
                   double settle_time = 0.1) {
  Scene s = test::polyhedron_scene(method);
  s.walls.push_back(test::plane_wall(floor_centre, Vec3::UnitZ(), 0.1));
  const double e = test::cube_edge(s.templates[0]);
  test::add_polyhedron(s, 0, Vec3::Zero(), turn);
  s.bodies[0].position.z() = 1e-4 - test::lowest_along(s, s.bodies[0], Vec3::UnitZ());
  test::set_steps_per_contact(s, 50);
  Solver solver(s, 1);
  const World& w = solver.world();
  const long long settle = std::llround(settle_time / s.time_step), watch = 100000;
  for (long long n = 0; n < settle; ++n) solver.step();
  Rest r{};
  r.expected = w.mass[0] * kG / s.particle_wall.normal_stiffness;
  r.overlap = e / 2 - w.position[0].z();
  const Vec3 settled = w.position[0];
  for (long long n = 0; n < watch; ++n) {
    solver.step();
    r.max_speed = std::max(r.max_speed, w.velocity[0].norm());
    r.max_spin = std::max(r.max_spin, w.angular_velocity[0].head<2>().norm());
    r.max_yaw = std::max(r.max_yaw, std::abs(w.angular_velocity[0].z()));
    const double ke = solver.kinetic_energy();
    if (n < watch / 10) r.energy_first = std::max(r.energy_first, ke);
    if (n >= watch - watch / 10) r.energy_last = std::max(r.energy_last, ke);
  }
  r.drift = (w.position[0] - settled).norm();
  r.end_overlap = e / 2 - w.position[0].z();
  return r;
}

// Bounds: overlap within 1 % of m g / k_n (= 2.8e-7 m); over 1e5 steps the centre moves less than 1e-9 m
// (0.4 % of the overlap), the speed stays below 1e-6 m/s and the rocking spin below 1e-4 rad/s (a corner
// moving 1e-6 m/s), and the kinetic energy at the end is no larger than at the start of the watch (plus
// 1e-18 J, the energy of a 1e-8 m/s drift, so that round-off does not count as growth). Twisting about the
// vertical is not bounded: the contact points' tangential springs resist it, but the paper's law has no
// tangential dashpot (2.1), so a twist left by the landing rings on at constant energy (the energy check
// still catches growth), as a Cundall-Strack spring does for spheres.
void expect_at_rest(const Rest& r, const char* label) {
  std::cout << label << ": overlap " << r.overlap << " m vs m g / k_n = " << r.expected << " m, drift "
            << r.drift << " m, max speed " << r.max_speed << " m/s, max rocking spin " << r.max_spin
            << " rad/s, max twist " << r.max_yaw << " rad/s, KE first " << r.energy_first << " J, last "
            << r.energy_last << " J\n";
  EXPECT_NEAR(r.overlap, r.expected, 0.01 * r.expected) << label;
  EXPECT_NEAR(r.end_overlap, r.expected, 0.01 * r.expected) << label;
  EXPECT_LT(r.drift, 1e-9) << label;
  EXPECT_LT(r.max_speed, 1e-6) << label;
  EXPECT_LT(r.max_spin, 1e-4) << label;
  EXPECT_LE(r.energy_last, r.energy_first + 1e-18) << label;
}

Quat yaw(double degrees) {
  return Quat(Eigen::AngleAxisd(degrees * kDeg, Vec3::UnitZ()));
}

// Inside one floor triangle (its diagonal is 42 mm away).
TEST(PolyhedronResting, FaceDownApproachTwo) {
  expect_at_rest(
      rest_on_floor(ContactPointMethod::kInsideVerticesAndEdgeCrossings, Vec3(0.03, 0.03, 0), yaw(0)),
      "cube on floor, #2");
}

TEST(PolyhedronResting, FaceDownApproachOne) {
  expect_at_rest(rest_on_floor(ContactPointMethod::kPenetratingVertices, Vec3(0.03, 0.03, 0), yaw(0)),
                 "cube on floor, #1");
}

// A cube never lands exactly flat: tilted by 0.01 degrees about a horizontal axis, it lands on a corner
// (the tilt lifts the far corners by 2.5e-6 m, nine times the resting overlap), rocks, and must come to
// rest as the flat-dropped cube does; it is given 0.2 s to settle instead of 0.1 s. Same bounds, approach
// #2 (polyhedron_patch.hpp: the weighted points give rocking a restoring moment and a dashpot). Approach #1
// is only reported: with one overlap at its own vertices it has no rocking stiffness (the paper's Fig. 5
// defect) and settles tilted (measured: 15 % short of m g / k_n at the centre, drifting 2e-8 m).
TEST(PolyhedronResting, TiltedLandingComesToRest) {
  const Quat tilted(Eigen::AngleAxisd(0.01 * kDeg, Vec3(1, 2, 0).normalized()));
  expect_at_rest(
      rest_on_floor(ContactPointMethod::kInsideVerticesAndEdgeCrossings, Vec3(0.03, 0.03, 0), tilted, 0.2),
      "cube landing tilted 0.01 deg, #2");
  const Rest one = rest_on_floor(ContactPointMethod::kPenetratingVertices, Vec3(0.03, 0.03, 0), tilted, 0.2);
  std::cout << "cube landing tilted 0.01 deg, #1 (reported only): overlap " << one.overlap << " m, drift "
            << one.drift << " m, rocking spin " << one.max_spin << " rad/s\n";
  EXPECT_LT(one.max_speed, 1e-5);  // it does not fly off either
}

// The floor's shared diagonal (x + y = 0.004 m here) crosses the bottom face 2.8 mm from its centre, and
// the cube is turned 25 degrees about z (no corner within 1.5 mm of the diagonal): both triangles' prisms
// touch the face, and the facet grouping must make them one contact (two would halve the overlap) with its
// force under the centre (anywhere else would spin the cube up).
TEST(PolyhedronResting, AcrossTheFloorDiagonal) {
  expect_at_rest(
      rest_on_floor(ContactPointMethod::kInsideVerticesAndEdgeCrossings, Vec3(0.002, 0.002, 0), yaw(25.0)),
      "cube across the diagonal, #2");
  expect_at_rest(rest_on_floor(ContactPointMethod::kPenetratingVertices, Vec3(0.002, 0.002, 0), yaw(25.0)),
                 "cube across the diagonal, #1");
}

// ---------------------------------------------------------------------------------------------------
// A cube on an incline, face on the slope, edges along and across it.

struct SlopeMotion {
  double acceleration;  // m/s^2 along the slope, least-squares fit of v(t) after 0.05 s
  double displacement;  // m along the slope, end minus start
  double max_tilt;      // rad, largest rotation from the start orientation
};

SlopeMotion release_on_slope(double theta_deg, double mu, double end_time) {
  const double theta = theta_deg * kDeg;
  Scene s = test::polyhedron_scene();
  s.particle_wall.friction = mu;
  const Vec3 n(std::sin(theta), 0.0, std::cos(theta));
  const Vec3 downhill(std::cos(theta), 0.0, -std::sin(theta));
  s.walls.push_back(test::plane_wall(Vec3::Zero(), n, 0.5));
  const double e = test::cube_edge(s.templates[0]);
  const double rest = s.templates[0].mass * kG * std::cos(theta) / s.particle_wall.normal_stiffness;
  // Starting 0.05 m uphill and 0.02 m aside of the plane's centre: the plane's diagonal runs along
  // downhill + y, so a cube sliding at a = 4 m/s^2 crosses it between 0.17 and 0.2 s (with mu = 0.1).
  test::add_polyhedron(s, 0, -0.05 * downhill + (e / 2 - rest) * n + Vec3(0, 0.02, 0),
                       Quat(Eigen::AngleAxisd(theta, Vec3::UnitY())));
  test::set_steps_per_contact(s, 50);
  Solver solver(s, 1);
  const World& w = solver.world();
  const Vec3 x0 = w.position[0];
  const Quat q0 = w.orientation[0];
  double st = 0, sv = 0, stt = 0, stv = 0, count = 0, max_tilt = 0;
  const long long steps = std::llround(end_time / s.time_step);
  for (long long k = 0; k < steps; ++k) {
    solver.step();
    max_tilt = std::max(max_tilt, test::rotation_angle(w.orientation[0], q0));
    const double t = w.time;
    if (t < 0.05) continue;
    const double v = w.velocity[0].dot(downhill);
    st += t, sv += v, stt += t * t, stv += t * v, ++count;
  }
  return {(count * stv - st * sv) / (count * stt - st * st), (w.position[0] - x0).dot(downhill), max_tilt};
}

// tan(10 deg) = 0.18 < mu = 0.3: the cube sticks. It only stretches the tangential spring,
// m g sin(theta) / k_t = 1.7e-7 m; sliding at even 1 % of g sin(theta) would cover 3.4e-4 m in 0.2 s.
// Bound: 1e-6 m.
TEST(PolyhedronIncline, SticksBelowTheFrictionAngle) {
  const double theta = 10.0, mu = 0.3;
  ASSERT_LT(std::tan(theta * kDeg), mu);
  const SlopeMotion m = release_on_slope(theta, mu, 0.2);
  std::cout << "cube on a 10 deg slope, mu 0.3: moved " << m.displacement << " m in 0.2 s, tilt "
            << m.max_tilt / kDeg << " deg\n";
  EXPECT_LT(std::abs(m.displacement), 1e-6);
}

// tan(30 deg) = 0.58 > mu = 0.1: the cube slides with a = g (sin(theta) - mu cos(theta)) within 2 %.
TEST(PolyhedronIncline, SlidesWithCoulombFriction) {
  const double theta = 30.0, mu = 0.1;
  ASSERT_GT(std::tan(theta * kDeg), mu);
  const SlopeMotion m = release_on_slope(theta, mu, 0.3);
  const double t = theta * kDeg;
  const double expected = kG * (std::sin(t) - mu * std::cos(t));
  std::cout << "cube on a 30 deg slope, mu 0.1: a = " << m.acceleration << " m/s^2 vs " << expected
            << ", tilt " << m.max_tilt / kDeg << " deg\n";
  EXPECT_NEAR(m.acceleration, expected, 0.02 * expected);
}

// ---------------------------------------------------------------------------------------------------
// Elastic (e = 1: no dashpot), frictionless impacts without gravity.

Scene elastic_scene(MultiContact mode) {
  Scene s = test::polyhedron_scene();
  s.gravity = Vec3::Zero();
  s.multi_contact = mode;
  for (ContactModel* m : {&s.particle_particle, &s.particle_wall}) {
    m->restitution = 1.0;
    m->friction = 0.0;
  }
  return s;
}

// Turns that put a face, an edge, or a vertex of the file-frame cube at -z.
Quat face_down() {
  return Quat::Identity();
}
Quat edge_down() {  // the edge along x
  return Quat(Eigen::AngleAxisd(45.0 * kDeg, Vec3::UnitX()));
}
Quat vertex_down() {  // the body diagonal (1, 1, 1) along z
  return Quat::FromTwoVectors(Vec3(1, 1, 1).normalized(), Vec3::UnitZ());
}
Quat tilt(double degrees, const Vec3& axis) {
  return Quat(Eigen::AngleAxisd(degrees * kDeg, axis.normalized()));
}

struct Collision {
  double ratio;    // kinetic energy after / before
  bool separated;  // no contact at the end
};

// A cube turned by `turn` moves at 0.5 m/s onto the floor (lowest vertex 0.1 mm above it), spinning at
// `spin`; 10 ms later it has bounced and left.
Collision cube_on_wall(const Quat& turn, const Vec3& spin, MultiContact mode) {
  Scene s = elastic_scene(mode);
  s.walls.push_back(test::plane_wall(Vec3(0.03, 0.03, 0), Vec3::UnitZ(), 0.1));
  test::add_polyhedron(s, 0, Vec3::Zero(), turn, Vec3(0, 0, -0.5), spin);
  s.bodies[0].position.z() = 1e-4 - test::lowest_along(s, s.bodies[0], Vec3::UnitZ());
  test::set_steps_per_contact(s, 50);
  Solver solver(s, 1);
  const double e0 = solver.kinetic_energy();
  const long long steps = std::llround(0.01 / s.time_step);
  for (long long n = 0; n < steps; ++n) solver.step();
  return {solver.kinetic_energy() / e0, lowest_vertex(solver, 0, Vec3::UnitZ()) > 0.0};
}

// Two cubes approach along z at 0.5 m/s each: `lower` turned by its turn, `upper` by its own, the upper
// one offset by `shift` in the horizontal plane; 0.1 mm between them.
Collision cube_on_cube(const Quat& lower, const Quat& upper, const Vec3& shift, const Vec3& spin,
                       MultiContact mode) {
  Scene s = elastic_scene(mode);
  test::add_polyhedron(s, 0, Vec3::Zero(), lower, Vec3(0, 0, 0.5), spin);
  test::add_polyhedron(s, 0, shift, upper, Vec3(0, 0, -0.5), -spin);
  const double top = -test::lowest_along(s, s.bodies[0], -Vec3::UnitZ());
  const double bottom = test::lowest_along(s, s.bodies[1], Vec3::UnitZ());
  s.bodies[1].position.z() = top - bottom + 1e-4;
  test::set_steps_per_contact(s, 50);
  Solver solver(s, 1);
  const double e0 = solver.kinetic_energy();
  const long long steps = std::llround(0.01 / s.time_step);
  for (long long n = 0; n < steps; ++n) solver.step();
  const World& w = solver.world();
  const bool apart = w.contacts.polyhedron.size() == 0 || !w.contacts.polyhedron.history[0].plane.valid ||
                     w.contacts.polyhedron.history[0].plane.warm.gap > 0.0;
  return {solver.kinetic_energy() / e0, apart};
}

struct ImpactCase {
  const char* name;
  Collision mean, sum;
};

// `check_sum`: whether the summed variant is held to the tolerance too (it is for single-feature
// impacts, where the number of points does not change).
void report_and_check(const std::vector<ImpactCase>& cases, double tolerance, bool check_sum = true) {
  for (const ImpactCase& c : cases) {
    std::cout << "elastic " << c.name << ": E_after / E_before = " << c.mean.ratio << " (mean), "
              << c.sum.ratio << " (sum)\n";
    EXPECT_TRUE(c.mean.separated) << c.name;
    EXPECT_TRUE(c.sum.separated) << c.name;
    EXPECT_NEAR(c.mean.ratio, 1.0, tolerance) << c.name << " (mean)";
    if (check_sum) {
      EXPECT_NEAR(c.sum.ratio, 1.0, tolerance) << c.name << " (sum)";
    }
  }
}

ImpactCase on_wall(const char* name, const Quat& turn, const Vec3& spin) {
  return {name, cube_on_wall(turn, spin, MultiContact::kMean), cube_on_wall(turn, spin, MultiContact::kSum)};
}
ImpactCase on_cube(const char* name, const Quat& lower, const Quat& upper, const Vec3& shift,
                   const Vec3& spin) {
  return {name, cube_on_cube(lower, upper, shift, spin, MultiContact::kMean),
          cube_on_cube(lower, upper, shift, spin, MultiContact::kSum)};
}

const Quat kEdgeAlongXUp = edge_down();  // turned 45 deg about x: edges along x at top and bottom
const Quat kEdgeAlongYDown(Eigen::AngleAxisd(45.0 * kDeg, Vec3::UnitY()));

// Impacts on one feature pair, whose contact points arrive together and stay the same set (a face, an
// edge, a vertex onto a face; two edges crossed at 90 degrees): the pair force is one spring along a fixed
// normal, conservative, so energy is kept to the integration error. Tolerance 1e-3 (measured: 3e-4 at
// most, the size the cluster collisions of cluster_dynamics_test show at a comparable step).
TEST(PolyhedronElastic, SingleFeatureImpactsConserveEnergy) {
  const Vec3 none = Vec3::Zero();
  report_and_check(
      {on_wall("wall face-face", face_down(), none), on_wall("wall edge-face", edge_down(), none),
       on_wall("wall vertex-face", vertex_down(), none),
       on_cube("pair face-face", face_down(), face_down(), Vec3(0.002, 0.001, 0), none),
       on_cube("pair edge-face", face_down(), kEdgeAlongYDown, Vec3(0.002, 0.001, 0), none),
       on_cube("pair vertex-face", face_down(), vertex_down(), Vec3(0.002, 0.001, 0), none),
       on_cube("pair edge-edge crossed", kEdgeAlongXUp, kEdgeAlongYDown, Vec3(0.001, 0.002, 0), none)},
      1e-3);
}

// Tilted and spinning impacts: a corner lands first, then an edge, then possibly a face, so the set of
// contact points changes during the contact. A physical elastic, frictionless collision keeps its
// energy; we accept 1 % either way for the default (weighted mean, polyhedron_patch.hpp). The sum's force
// jumps in size whenever a point appears, so it is reported, not held to that. Measured (50 steps per
// contact): the cases below within 3.3e-3 with the mean (sum: "wall face-face spinning" +2.2 %).
TEST(PolyhedronElastic, TiltedAndSpinningImpactsConserveEnergy) {
  const Vec3 none = Vec3::Zero();
  const Vec3 spin(3.0, -5.0, 2.0);  // rad/s
  report_and_check(
      {on_wall("wall face-face tilted 3 deg", tilt(3.0, Vec3(1, 2, 0)) * face_down(), none),
       on_wall("wall edge-face tilted 10 deg", tilt(10.0, Vec3(2, -1, 0)) * edge_down(), none),
       on_wall("wall vertex-face tilted 10 deg", tilt(10.0, Vec3(1, 1, 0)) * vertex_down(), none),
       on_wall("wall face-face spinning", face_down(), spin),
       on_cube("pair edge-edge tilted 10 deg", kEdgeAlongXUp, tilt(10.0, Vec3(1, 1, 0)) * kEdgeAlongYDown,
               Vec3(0.001, 0.002, 0), none),
       on_cube("pair vertex-face spinning", face_down(), vertex_down(), Vec3(0.002, 0.001, 0), spin)},
      1e-2, false);
}

// The one case the model does not conserve: a cube face tilted by 3 degrees onto another cube's face.
// The common plane of two nearly parallel faces is "either parallel to the upper face of cube 1 or to the
// bottom face of cube 2" (paper, 3.3), and it switches between the two during the contact, so the normal
// force turns by 3 degrees in one step; the force is not the gradient of a potential. Recorded, with a
// bound that catches the model getting worse (solver/DESIGN.md, "Polyhedra: what is not conservative").
// Measured: +15 % (mean), -30 % (sum); before the overlap weights the mean gained 71 %.
TEST(PolyhedronElastic, TiltedFaceOnFaceIsTheKnownNonConservativeCase) {
  const ImpactCase c = on_cube("pair face-face tilted 3 deg", face_down(), tilt(3.0, Vec3(1, 2, 0)),
                               Vec3(0.002, 0.001, 0), Vec3::Zero());
  std::cout << "elastic " << c.name << ": E_after / E_before = " << c.mean.ratio << " (mean), " << c.sum.ratio
            << " (sum)\n";
  EXPECT_TRUE(c.mean.separated);
  EXPECT_LT(std::abs(c.mean.ratio - 1.0), 0.2);
}

// ---------------------------------------------------------------------------------------------------
// Spheres against cubes (sphere_polyhedron.hpp).

// A PE sphere (d = 25 mm, m = 7.77 g) dropped from 0.1 mm onto the centre of the top face of a heavy cube
// that rests on the floor comes to rest with overlap m g / k_n (within 1 %), measured from the cube's top
// face. Centred, because an off-centre load rocks the cube on the floor (see TiltedLandingComesToRest).
TEST(SpherePolyhedron, SphereRestsOnACubeFace) {
  Scene s = test::polyhedron_scene();
  s.templates[0] = make_polyhedron_template("heavy cube", test::cube_shape(), 950e3);
  const int sphere = test::add_template(s, make_sphere_template("sphere", 0.0125, 950.0));
  s.walls.push_back(test::plane_wall(Vec3(0.05, 0.05, 0), Vec3::UnitZ(), 0.1));
  const double e = test::cube_edge(s.templates[0]);
  const double r = 0.0125, m = s.templates[sphere].mass, big = s.templates[0].mass;
  const double k = s.particle_particle.normal_stiffness;
  const double cube_z = e / 2 - (big + m) * kG / s.particle_wall.normal_stiffness;
  test::add_polyhedron(s, 0, Vec3(0, 0, cube_z));
  BodyInit b;
  b.template_index = sphere;
  b.position = Vec3(0, 0, cube_z + e / 2 + r + 1e-4);
  s.bodies.push_back(b);
  test::set_steps_per_contact(s, 50);
  Solver solver(s, 1);
  const World& w = solver.world();
  const long long steps = std::llround(0.3 / s.time_step);
  double max_speed = 0.0;
  for (long long n = 0; n < steps; ++n) {
    solver.step();
    if (n > steps / 2) max_speed = std::max(max_speed, w.velocity[1].norm());
  }
  const Vec3 top_normal =
      w.orientation[0] * (s.templates[0].polyhedron->input_rotation().transpose() * Vec3::UnitZ());
  const double overlap = r - top_normal.dot(w.position[1] - w.position[0]) + e / 2;
  const double expected = m * kG / k;
  std::cout << "sphere on a heavy cube: overlap " << overlap << " m vs m g / k_n = " << expected
            << " m, sphere speed in the last 0.15 s below " << max_speed << " m/s\n";
  EXPECT_NEAR(overlap, expected, 0.01 * expected);
  EXPECT_LT(max_speed, 1e-4);  // the heavy cube still rings on the floor at ~1e-5 m/s; the sphere follows
}

// A PE sphere dropped from 1 mm onto the centre of a cube resting on the floor (the sphere is 2.7 times
// heavier than the cube, so the pair bounces for a while): after 0.4 s both are at rest, the sphere on the
// cube with overlap m_s g / k_n and the cube on the floor with (m_c + m_s) g / k_n (1 %).
TEST(SpherePolyhedron, SphereDroppedOnACubeOnTheFloor) {
  Scene s = test::polyhedron_scene();
  const int sphere = test::add_template(s, make_sphere_template("sphere", 0.0125, 950.0));
  s.walls.push_back(test::plane_wall(Vec3(0.05, 0.05, 0), Vec3::UnitZ(), 0.1));
  const double e = test::cube_edge(s.templates[0]);
  const double r = 0.0125, ms = s.templates[sphere].mass, mc = s.templates[0].mass;
  const double k = s.particle_particle.normal_stiffness;
  test::add_polyhedron(s, 0, Vec3(0, 0, e / 2 - mc * kG / k));
  BodyInit b;
  b.template_index = sphere;
  b.position = Vec3(0, 0, e + r + 0.001);
  s.bodies.push_back(b);
  test::set_steps_per_contact(s, 50);
  Solver solver(s, 1);
  const World& w = solver.world();
  const long long steps = std::llround(0.4 / s.time_step);
  for (long long n = 0; n < steps; ++n) solver.step();
  const double floor_overlap = e / 2 - w.position[0].z();
  const double sphere_overlap = r - (w.position[1].z() - w.position[0].z()) + e / 2;
  std::cout << "sphere dropped on a cube: sphere overlap " << sphere_overlap << " m vs " << ms * kG / k
            << ", floor overlap " << floor_overlap << " m vs " << (mc + ms) * kG / k << ", speeds "
            << w.velocity[0].norm() << ", " << w.velocity[1].norm() << " m/s\n";
  EXPECT_NEAR(sphere_overlap, ms * kG / k, 0.01 * ms * kG / k);
  EXPECT_NEAR(floor_overlap, (mc + ms) * kG / k, 0.01 * (mc + ms) * kG / k);
  // Vertically at rest; sideways the cube's point springs on the floor (no tangential dashpot, 2.1) may
  // still ring, at constant energy.
  std::cout << "  cube velocity " << w.velocity[0].transpose() << ", sphere velocity "
            << w.velocity[1].transpose() << "\n";
  EXPECT_LT(std::abs(w.velocity[0].z()), 1e-6);
  EXPECT_LT(std::abs(w.velocity[1].z()), 1e-6);
  EXPECT_LT(w.velocity[0].norm(), 1e-5);
  EXPECT_LT(w.velocity[1].norm(), 1e-5);
}

// Head-on, no gravity, onto the centre of a free cube's face: the rebound is the closed form of the
// linear spring-dashpot for the pair's reduced mass, e = 0.7 within 1 % (as impact_test.cpp for spheres).
TEST(SpherePolyhedron, HeadOnImpactRestitution) {
  Scene s = test::polyhedron_scene();
  s.gravity = Vec3::Zero();
  s.particle_particle.friction = 0.0;
  const int sphere = test::add_template(s, make_sphere_template("sphere", 0.0125, 950.0));
  const double e = test::cube_edge(s.templates[0]);
  test::add_polyhedron(s, 0, Vec3::Zero());
  BodyInit b;
  b.template_index = sphere;
  b.position = Vec3(0, 0, e / 2 + 0.0125 + 1e-4);
  b.velocity = Vec3(0, 0, -0.5);
  s.bodies.push_back(b);
  test::set_steps_per_contact(s, 100);
  Solver solver(s, 1);
  const World& w = solver.world();
  const long long steps = std::llround(0.005 / s.time_step);
  for (long long n = 0; n < steps; ++n) solver.step();
  const double ratio = (w.velocity[1].z() - w.velocity[0].z()) / 0.5;
  std::cout << "sphere on a free cube, head on: restitution " << ratio << " vs 0.7, cube spin "
            << w.angular_velocity[0].norm() << " rad/s\n";
  EXPECT_NEAR(ratio, 0.7, 0.007);
  EXPECT_LT(w.angular_velocity[0].norm(), 1e-6);  // central impact: no torque
}

}  // namespace
}  // namespace polydem
