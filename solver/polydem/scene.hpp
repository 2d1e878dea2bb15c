// The validated, immutable description of a simulation: what the user wrote, with every unit checked,
// plus what follows from it alone (shape mass properties, wall meshes, initial bodies). Nothing in here
// changes during a run; the mutable state lives in World.
#pragma once

#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "polydem/common_plane.hpp"
#include "polydem/contact_points.hpp"
#include "polydem/polyhedron_shape.hpp"
#include "polydem/types.hpp"
#include "polydem/wall_mesh.hpp"

namespace polydem {

// Which force law a contact model uses: the paper's linear spring-dashpot with a Cundall-Strack
// tangential spring (Hoehner et al. 2012, 2.1), or Hertz-Mindlin (the law of LIGGGHTS' `model hertz`).
enum class ContactLaw { kLinear, kHertzMindlin };

// The parameters of a contact between two materials (or a material and the walls). Linear: k_n, k_t
// ratio, e_n, mu. Hertz-Mindlin: E, nu, e_n, mu (stiffness follows from the overlap).
struct ContactModel {
  ContactLaw law = ContactLaw::kLinear;
  double normal_stiffness = 1e5;      // k_n, N/m (linear)
  double tangential_stiffness = 0.0;  // k_t, N/m (linear)
  double restitution = 0.7;           // e_n, normal coefficient of restitution, 0 < e <= 1
  double friction = 0.3;              // mu, Coulomb coefficient
  double youngs_modulus = 0.0;        // E, Pa (Hertz-Mindlin)
  double poisson_ratio = 0.0;         // nu, - (Hertz-Mindlin)
};

// A sphere is one contact sphere at the centre of mass; a cluster (multi-sphere particle, Hoehner et al.
// 2012, 2.2) is several rigidly joined, possibly overlapping contact spheres; a polyhedron (2.3) is a
// convex polyhedron in contact through the common plane (3).
enum class ShapeKind { kSphere, kCluster, kPolyhedron };

// A body shape with its mass properties in the body frame (principal axes, origin at the centre of mass).
struct ShapeTemplate {
  std::string name;
  ShapeKind kind = ShapeKind::kSphere;
  double radius = 0.0;           // sphere radius, m (spheres); largest sub-sphere radius (clusters)
  double bounding_radius = 0.0;  // radius of the sphere about the centre of mass enclosing the body, m
  double density = 0.0;          // kg/m^3
  double mass = 0.0;             // kg
  Vec3 principal_inertia = Vec3::Zero();  // kg m^2
  // Contact spheres in the body frame; one at the origin for a sphere, none for a polyhedron.
  std::vector<Vec3> sphere_centers;  // m
  std::vector<double> sphere_radii;  // m
  // The geometry of a polyhedron (body frame = the shape's principal frame), shared by its bodies.
  std::shared_ptr<const PolyhedronShape> polyhedron;
  // True when orientation cannot matter: isotropic inertia and every contact sphere at the centre of
  // mass. Such bodies skip the rotation update, as spheres do.
  bool rotation_free = true;
  std::string summary;  // what loading the template found (mass properties), for the log
};

ShapeTemplate make_sphere_template(std::string name, double radius, double density);
// centers/radii in the principal-axes body frame; mass and principal inertia already computed (from the
// union of the spheres). A single sphere at the origin gives exactly make_sphere_template's body.
ShapeTemplate make_cluster_template(std::string name, std::vector<Vec3> centers, std::vector<double> radii,
                                    double density, double mass, const Vec3& principal_inertia);

// A polyhedron body of the given density; bounding radius and mass properties from the shape.
ShapeTemplate make_polyhedron_template(std::string name, std::shared_ptr<const PolyhedronShape> shape,
                                       double density);

// How the forces of a body pair with several contact points combine: the mean (Hoehner et al. 2012,
// eqs. 3-4 and 7-8; keeps the pair's effective stiffness at k_n) or the sum.
enum class MultiContact { kMean, kSum };

// How polyhedra touch (Hoehner et al. 2012, 3): the plane search and the contact-point definition.
struct PolyhedronContact {
  CommonPlaneSettings plane;
  ContactPointSettings points;
  // Polyhedron-wall contacts: each wall triangle is a prism of this depth behind the wall (m), so the
  // same plane search serves them (solver/DESIGN.md). 0: half the smallest polyhedron bounding radius.
  double wall_prism_depth = 0.0;
};

struct BodyInit {
  int template_index = 0;
  Vec3 position = Vec3::Zero();
  Quat orientation = Quat::Identity();
  Vec3 velocity = Vec3::Zero();
  Vec3 angular_velocity = Vec3::Zero();
};

// Bodies that enter after t = 0 (fill.hpp: the pour). A batch enters, all at once, at the end of the first
// step at which no live body reaches above `clear_below` (centre height + bounding radius), so it never
// lands inside another body. Batches enter in order.
struct InsertionBatch {
  double clear_below = 0.0;  // m
  std::vector<BodyInit> bodies;
};

// The hopper probe: what counts as "in the hopper" and where bodies leave the simulation.
struct HopperProbe {
  double floor_z =
      0.0;  // m: orifice plane; a body whose centre is below floor_z - bounding radius is discharged
  double sink_z = -0.1;          // m: bodies whose centre falls below this are removed from the simulation
  double gate_open_start = 0.0;  // s: time at which the gate starts to open (the settled-bed record)
  double gate_open_end = 0.0;    // s: time at which the orifice is fully open (for postproc windows)
};

// When the run driver may end a run before the end time (run.hpp): the hopper is empty, or the flow has
// stopped, meaning no body has been discharged for `idle_time`, the kinetic energy of the bodies per
// kilogram in the hopper is at most `kinetic_energy` and no body in the hopper has moved faster than
// `max_speed` on average over the last `idle_time` (run.hpp says why a mean). Never before the orifice is fully open plus `margin`, so the start of the discharge is
// always seen.
struct StopCriterion {
  bool enabled = false;
  double idle_time = 1.0;        // s
  double kinetic_energy = 1e-6;  // J/kg (translation and rotation)
  double max_speed = 1e-3;       // m/s
  double margin = 0.5;           // s after the orifice is fully open
};

struct OutputSettings {
  double frame_interval = 0.05;  // s between VTU frames
  double mass_interval = 1e-3;   // s between mass.csv rows
  // s of wall-clock time between checkpoints (run.hpp, checkpoint.hpp); 0: none at intervals. Wall
  // time, not simulated time: it bounds the work a kill can lose whatever a step costs.
  double checkpoint_interval = 300.0;
};

// Resting bodies sleep (sleep.hpp): off by default.
struct SleepSettings {
  bool enabled = false;
  double speed = 5e-3;  // m/s: a body is slow below it, by its centre's speed and by |w| times its radius
  double time = 0.1;    // s: how long a body must stay slow, with no fast neighbour, before it sleeps
};

struct Scene {
  std::string source;                    // scene file path, or a label for scenes built in code
  Vec3 gravity = Vec3(0.0, 0.0, -9.81);  // m/s^2
  double time_step = 1e-5;               // s
  double end_time = 1.0;                 // s
  bool allow_coarse_step = false;        // accept fewer than kMinStepsPerContact steps per contact
  double skin = 2.5e-3;                  // m: Verlet skin added to the neighbour search radius
  ContactModel particle_particle;
  ContactModel particle_wall;
  MultiContact multi_contact = MultiContact::kMean;
  PolyhedronContact polyhedron_contact;
  SleepSettings sleep;
  std::vector<ShapeTemplate> templates;
  std::vector<Wall> walls;
  std::vector<BodyInit> bodies;            // at t = 0
  std::vector<InsertionBatch> insertions;  // later, in order
  // s: every batch must have entered by then (the gate starts to open), else the run stops with an error.
  double insertion_deadline = std::numeric_limits<double>::infinity();
  HopperProbe probe;
  StopCriterion stop;
  OutputSettings output;
  std::uint64_t seed = 1;
  // Every scene key with its resolved value, in file order, for run.json.
  std::vector<std::pair<std::string, std::string>> resolved;
  // The files the scene was read from (the scene file, the files it includes, shape templates and wall
  // meshes), and a hash over the resolved values and the bytes of the shape and mesh files: two runs
  // with the same hash started from the same simulation input, whatever the comments or the layout of
  // the scene files (run.json).
  std::vector<std::string> input_files;
  std::uint64_t input_hash = 0;
  // Things worth telling the user when the scene loads (template mass properties, ...).
  std::vector<std::string> notes;
};

inline constexpr double kMinStepsPerContact = 20.0;

// The depth of the wall prisms polyhedra meet (PolyhedronContact::wall_prism_depth resolved; 0 when the
// scene has no polyhedra).
double wall_prism_depth(const Scene& scene);

// Duration of an undamped-to-damped linear contact between masses with reduced mass m_eff (the damped
// linear oscillator): t_c = pi / sqrt(k/m_eff - (c/2m_eff)^2).
double contact_duration(const ContactModel& model, double reduced_mass);
// Dashpot coefficient c_n that gives the model's restitution for reduced mass m_eff:
// c_n = 2 zeta sqrt(k m_eff) with zeta = -ln e / sqrt(pi^2 + ln^2 e).
double normal_damping(const ContactModel& model, double reduced_mass);

struct ShortestContact {
  double duration;   // s
  std::string pair;  // "sphere-wall", ...
};
ShortestContact shortest_contact(const Scene& scene);

// time.dt = auto: this many steps per shortest contact.
inline constexpr double kAutoStepsPerContact = 50.0;

// Checks the scene's time step against the contact duration of the lightest pair (for rotating bodies
// the rotational stiffness counts too: the mass is min(m, I_min / R^2)); throws InputError
// naming time.dt when there are fewer than kMinStepsPerContact steps per contact, unless allowed.
// Returns the smallest contact duration found.
double check_time_step(const Scene& scene);

}  // namespace polydem
