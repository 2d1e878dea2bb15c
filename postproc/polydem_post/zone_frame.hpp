// One particle frame as the zones analysis sees it: every body's centre and velocity (the coarse-grained
// field needs both, in all three components), plus the frame's whole grid, so that a copy of the frame
// can carry the per-particle zone without losing any array ParaView shows. Points are merged into bodies
// by id here, as in particle_frame.hpp, so no cluster is counted once per sub-sphere.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <vector>

#include <vtkSmartPointer.h>
#include <vtkUnstructuredGrid.h>

#include "polydem_post/run_collection.hpp"

namespace polydem {

struct ZoneFrame {
  std::filesystem::path file;
  double time = 0.0;                // s, field data
  double probe_floor_z = 0.0;       // m, field data: the orifice plane
  double gate_open_end_time = 0.0;  // s, field data

  // One entry per body, in the order of its first point; one array per field.
  std::vector<std::int64_t> id;
  std::vector<double> mass;                     // kg
  std::vector<double> bounding_radius;          // m
  std::vector<std::array<double, 3>> center;    // m
  std::vector<std::array<double, 3>> velocity;  // m/s

  // The frame as read (every array), and for each of its points the body it belongs to.
  vtkSmartPointer<vtkUnstructuredGrid> grid;
  std::vector<std::size_t> body_of_point;
};

// Throws InputError naming the file when it is missing or unreadable, lacks a field or point array used
// here (time, probe_floor_z, gate_open_end_time; id, mass, bounding_radius, center, velocity), has an
// array of the wrong width, holds a non-finite value, or gives one body different values on two points.
ZoneFrame read_zone_frame(const std::filesystem::path& file);

// A frame of a run's collection: read_zone_frame, and also an InputError when the file has gone since the
// collection was read, or when its field-data time is not the time run.pvd lists it at (run_collection.hpp).
ZoneFrame read_listed_zone_frame(const FrameEntry& entry, const RunCollection& collection);

}  // namespace polydem
