// What the zones analysis needs from a run's run.json: whether the run finished, which study cell it is
// (design, shape, contact-point approach) and the hopper's geometry, read through read_run_info
// (run_info.hpp), which takes the scene values as JSON numbers or, from older files, as text. A missing
// key or a value of the wrong kind is an error naming run.json and the key.
#pragma once

#include <filesystem>
#include <string>

namespace polydem {

// The hopper of hoppers/README.md ("Geometry conventions"): a W x D box over a pyramidal section whose
// four walls rise at alpha from the horizontal from the edges of a square orifice centred on x = y = 0 in
// the orifice plane (alpha = 0: flat bottom). Heights here are measured from the orifice plane.
struct ZoneHopper {
  double width = 0.0;             // W, m (x)
  double depth = 0.0;             // D, m (y)
  double height = 0.0;            // H, m: vertical box walls, above the sloped section
  double hopper_angle_deg = 0.0;  // alpha, degrees from the horizontal
  double orifice_width = 0.0;     // m (x)
  double orifice_depth = 0.0;     // m (y)

  // Half-width of the interior in x (and in y) at height z above the orifice plane: the sloped wall
  // through the orifice edge, z = (|x| - orifice_width / 2) tan(alpha), until it meets the box wall.
  double half_width_at(double z) const;
  double half_depth_at(double z) const;
  // Height of the sloped section (the larger of its x and y rises), m; 0 for a flat bottom.
  double section_height() const;
  double top() const { return section_height() + height; }
};

struct ZoneRunInfo {
  std::filesystem::path run_json;
  std::string status;          // "finished", "running" or "failed" (the solver's words)
  int design = 0;              // hopper.design
  std::string shape;           // particles.shape
  int contact_points = 2;      // polyhedra.contact_points (the paper's approach #1 or #2)
  double gate_open_end = 0.0;  // s, hopper.gate_open_end
  ZoneHopper hopper;

  bool polyhedral() const;  // ps1, ps2, ps3 or polyhedron: the approach matters
};

// Throws InputError naming run.json when it is missing, not JSON, lacks "status" or "scene", or a scene
// key above is missing or not a number.
ZoneRunInfo read_zone_run_info(const std::filesystem::path& run_dir);

// Throws InputError naming run.json unless status is "finished": a run still running or stopped by an
// error has frames, but not the ones a finished run would have.
void require_finished(const ZoneRunInfo& info);

}  // namespace polydem
