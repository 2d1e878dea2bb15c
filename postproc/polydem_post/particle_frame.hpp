// One particles_NNNNNN.vtu reduced to its bodies. A frame has one point per sphere, and a cluster's
// body-level values are repeated on each of its sub-spheres, so every sum over bodies must first
// collapse points to bodies by id; doing that here, once, means no caller can count a cluster twice.
// Only the arrays the hopper probe needs are read (VTK skips the others), which keeps a pass over a
// long run cheap.
#pragma once

#include <cstdint>
#include <filesystem>
#include <vector>

namespace polydem {

struct ParticleFrame {
  std::filesystem::path file;

  // Field data (output_contract.hpp).
  double time = 0.0;  // s
  int format_version = 0;
  double probe_floor_z = 0.0;       // m, the orifice plane
  double initial_mass = 0.0;        // kg
  double discharged_mass = 0.0;     // kg, booked by the solver's sink
  double gate_open_end_time = 0.0;  // s, orifice fully open

  // One entry per body, in the order of each body's first point; one array per field.
  std::vector<std::int64_t> id;
  std::vector<double> mass;             // kg
  std::vector<double> center_z;         // m
  std::vector<double> bounding_radius;  // m
};

// Throws InputError naming the file when it is missing or unreadable, fails the structure check of
// vtu_structure_check.hpp (damage VTK's reader would crash on or over-allocate for), lacks a field or
// point array the probe needs, has an array of the wrong type or width, holds a non-finite value in the
// arrays it reads (id, mass, all of center, bounding_radius, the field data), has a format_version this
// reader does not know, or gives one body different values on different points. Arrays it does not read
// (velocity, force, ...) are not checked: they cannot change a result here.
ParticleFrame read_particle_frame(const std::filesystem::path& file);

}  // namespace polydem
