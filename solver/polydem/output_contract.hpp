// The frame contract between the solver's writers and every reader (postproc, ParaView pipelines, tests).
// Changing a name here changes the file format: bump kFrameFormatVersion and keep readers of the old
// version working.
//
// particles_NNNNNN.vtu  spheres and clusters: one point per sphere (per sub-sphere), VTK_VERTEX cells;
//                       polyhedra: one VTK_POLYHEDRON cell per body on its world vertices (radius 0).
//                       Per-point arrays below, body-level values repeated on every point of the body;
//                       per-cell arrays (the body's value on each of its cells: its vertex cells, or
//                       its polyhedron cell) id, template, mass, orientation, velocity,
//                       vertical_velocity, angular_velocity, force.
// walls_NNNNNN.vtu      wall triangles at their pose at the frame time; cell array kWallId.
// run.pvd               the collection: each frame's particle file (part 0) and wall file (part 1).
// particles.pvd         the particle files alone, and walls.pvd the wall files alone (part 0 each), for
// walls.pvd             ParaView: a filter on one does not see the other (FrameWriter::kParticlesPvdName).
// mass.csv              the solver's high-rate record of the hopper probe, columns kMassCsvHeader.
// run.json              status, provenance, summary (written by run.cpp; postproc's run_info reads it).
// checkpoint.bin        the whole state, for --resume (checkpoint.hpp); removed when the run finishes.
// final_state.bin       a finished run's last state, for --branch (kFinalStateName).
#pragma once

#include <string_view>

namespace polydem::contract {

// Version 2 added polyhedron cells, `orientation` and the cell arrays; version-1 readers of points and
// their arrays work unchanged.
inline constexpr int kFrameFormatVersion = 2;
inline constexpr int kOldestReadableFormatVersion = 1;

// Per-point arrays of particles_NNNNNN.vtu.
inline constexpr std::string_view kId = "id";                           // body id, Int64
inline constexpr std::string_view kTemplate = "template";               // template index, Int32
inline constexpr std::string_view kMass = "mass";                       // body mass, kg
inline constexpr std::string_view kRadius = "radius";                   // sphere (sub-sphere) radius, m
inline constexpr std::string_view kBoundingRadius = "bounding_radius";  // body bounding radius, m
inline constexpr std::string_view kCenter = "center";                   // body centre of mass, m (3)
inline constexpr std::string_view kOrientation = "orientation";  // body -> world unit quaternion (w, x, y, z)
inline constexpr std::string_view kVelocity = "velocity";        // body velocity, m/s (3)
inline constexpr std::string_view kVerticalVelocity = "vertical_velocity";  // body velocity z, m/s
inline constexpr std::string_view kAngularVelocity = "angular_velocity";    // rad/s (3), world frame
inline constexpr std::string_view kForce = "force";                         // total contact force, N (3)

// Field data of particles_NNNNNN.vtu: enough to evaluate the hopper probe from the frame alone.
inline constexpr std::string_view kFieldTime = "time";  // s
inline constexpr std::string_view kFieldFormatVersion = "format_version";
inline constexpr std::string_view kFieldProbeFloorZ = "probe_floor_z";       // m: orifice plane
inline constexpr std::string_view kFieldInitialMass = "initial_mass";        // kg
inline constexpr std::string_view kFieldDischargedMass = "discharged_mass";  // kg, booked by the solver
inline constexpr std::string_view kFieldGateOpenEnd = "gate_open_end_time";  // s: orifice fully open

// Cell data of walls_NNNNNN.vtu.
inline constexpr std::string_view kWallId = "wall_id";

// A body counts as discharged once its centre is below probe_floor_z - bounding_radius: it has
// passed the orifice plane completely. Everything not discharged is in the hopper. The solver books it
// once (a body cannot rise back through the orifice). mass.csv masses are sums of body masses rounded to
// whole picograms (1e-15 kg), so they agree with double sums over a frame to about 1e-15 kg per body.
inline constexpr std::string_view kMassCsvHeader =
    "time_s,mass_in_hopper_kg,discharged_mass_kg,bodies_in_hopper,bodies_discharged";

inline constexpr int kPvdParticlesPart = 0;  // "part" attribute of run.pvd entries
inline constexpr int kPvdWallsPart = 1;
inline constexpr std::string_view kPvdName = "run.pvd";
inline constexpr std::string_view kMassCsvName = "mass.csv";
inline constexpr std::string_view kRunJsonName = "run.json";
inline constexpr std::string_view kCheckpointName = "checkpoint.bin";
// A finished run's last state in the checkpoint format: not for --resume (the run has ended) but for
// --branch, to go on from it with keys changed (a later end time, the flow stop off).
inline constexpr std::string_view kFinalStateName = "final_state.bin";
inline constexpr std::string_view kParticlesPrefix = "particles_";
inline constexpr std::string_view kWallsPrefix = "walls_";

}  // namespace polydem::contract
