#include "polydem_post/zone_run_info.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "polydem_post/errors.hpp"
#include "polydem_post/run_info.hpp"

namespace polydem {

namespace {

double tan_deg(double degrees) {
  return std::tan(degrees * std::numbers::pi / 180.0);
}

// The sloped wall rises from the orifice edge at alpha until it meets the box wall at `box_half`.
double half_extent_at(double z, double orifice_half, double box_half, double alpha_deg) {
  if (alpha_deg <= 0.0) return box_half;
  return std::min(box_half, orifice_half + z / tan_deg(alpha_deg));
}

// A scene value that must be a small whole number (design, contact-point approach).
int scene_integer(const RunInfo& run, const std::string& key) {
  const double value = run.scene_number(key);
  if (!(value >= 0.0 && value <= 1000000.0) || value != std::floor(value)) {
    throw InputError(run.file, "scene key '" + key + "' is not a small whole number");
  }
  return static_cast<int>(value);
}

double finite_scene_number(const RunInfo& run, const std::string& key) {
  const double value = run.scene_number(key);
  if (!std::isfinite(value)) throw InputError(run.file, "scene key '" + key + "' is not a finite number");
  return value;
}

}  // namespace

double ZoneHopper::half_width_at(double z) const {
  return half_extent_at(z, orifice_width / 2.0, width / 2.0, hopper_angle_deg);
}

double ZoneHopper::half_depth_at(double z) const {
  return half_extent_at(z, orifice_depth / 2.0, depth / 2.0, hopper_angle_deg);
}

double ZoneHopper::section_height() const {
  if (hopper_angle_deg <= 0.0) return 0.0;
  return std::max(width - orifice_width, depth - orifice_depth) / 2.0 * tan_deg(hopper_angle_deg);
}

bool ZoneRunInfo::polyhedral() const {
  return shape == "ps1" || shape == "ps2" || shape == "ps3" || shape == "polyhedron";
}

ZoneRunInfo read_zone_run_info(const std::filesystem::path& run_dir) {
  const RunInfo run = read_run_info(run_dir);
  ZoneRunInfo info;
  info.run_json = run.file;
  const std::filesystem::path& file = info.run_json;
  info.status = run.status;
  info.design = scene_integer(run, "hopper.design");
  info.shape = run.scene_text("particles.shape");
  info.contact_points = scene_integer(run, "polyhedra.contact_points");
  info.gate_open_end = finite_scene_number(run, "hopper.gate_open_end");
  ZoneHopper& hopper = info.hopper;
  hopper.width = finite_scene_number(run, "hopper.width");
  hopper.depth = finite_scene_number(run, "hopper.depth");
  hopper.height = finite_scene_number(run, "hopper.height");
  hopper.hopper_angle_deg = finite_scene_number(run, "hopper.hopper_angle_deg");
  hopper.orifice_width = finite_scene_number(run, "hopper.orifice_width");
  hopper.orifice_depth = finite_scene_number(run, "hopper.orifice_depth");
  if (!(hopper.width > 0.0 && hopper.depth > 0.0 && hopper.height > 0.0 && hopper.orifice_width > 0.0 &&
        hopper.orifice_depth > 0.0 && hopper.orifice_width < hopper.width &&
        hopper.orifice_depth < hopper.depth && hopper.hopper_angle_deg >= 0.0 &&
        hopper.hopper_angle_deg < 90.0)) {
    throw InputError(file,
                     "the hopper keys do not describe a hopper (sizes > 0, orifice inside the box, "
                     "0 <= hopper_angle_deg < 90)");
  }
  return info;
}

void require_finished(const ZoneRunInfo& info) {
  if (info.status != "finished") {
    throw InputError(info.run_json, "status is '" + info.status +
                                        "': the run has not finished, so its frames are not those of a "
                                        "complete run (pass --allow-unfinished to analyse them anyway)");
  }
}

}  // namespace polydem
