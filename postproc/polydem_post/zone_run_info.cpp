#include "polydem_post/zone_run_info.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <numbers>

#include <nlohmann/json.hpp>

#include "polydem/output_contract.hpp"
#include "polydem_post/errors.hpp"
#include "polydem_post/number_text.hpp"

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

const nlohmann::json& scene_value(const std::filesystem::path& file, const nlohmann::json& scene,
                                  const std::string& key) {
  const auto found = scene.find(key);
  if (found == scene.end()) throw InputError(file, "scene has no key '" + key + "'");
  if (!found->is_string()) throw InputError(file, "scene key '" + key + "' is not a string");
  return *found;
}

double scene_number(const std::filesystem::path& file, const nlohmann::json& scene, const std::string& key) {
  const std::string text = scene_value(file, scene, key).get<std::string>();
  const auto value = parse_double(text);
  if (!value || !std::isfinite(*value)) {
    throw InputError(file, "scene key '" + key + "' is '" + text + "', expected a number");
  }
  return *value;
}

int scene_integer(const std::filesystem::path& file, const nlohmann::json& scene, const std::string& key) {
  const std::string text = scene_value(file, scene, key).get<std::string>();
  const auto value = parse_int64(text);
  if (!value || *value < 0 || *value > 1000000) {
    throw InputError(file, "scene key '" + key + "' is '" + text + "', expected a small whole number");
  }
  return static_cast<int>(*value);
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
  ZoneRunInfo info;
  info.run_json = run_dir / contract::kRunJsonName;
  const std::filesystem::path& file = info.run_json;
  if (!std::filesystem::is_regular_file(file)) {
    throw InputError(file, "missing; a run directory holds the run.json the solver writes");
  }
  std::ifstream stream(file);
  const nlohmann::json json = nlohmann::json::parse(stream, nullptr, /*allow_exceptions=*/false);
  if (json.is_discarded() || !json.is_object()) throw InputError(file, "is not a JSON object");
  const auto status = json.find("status");
  if (status == json.end() || !status->is_string()) throw InputError(file, "has no \"status\" string");
  info.status = status->get<std::string>();
  const auto scene = json.find("scene");
  if (scene == json.end() || !scene->is_object()) throw InputError(file, "has no \"scene\" object");

  info.design = scene_integer(file, *scene, "hopper.design");
  info.shape = scene_value(file, *scene, "particles.shape").get<std::string>();
  info.contact_points = scene_integer(file, *scene, "polyhedra.contact_points");
  info.gate_open_end = scene_number(file, *scene, "hopper.gate_open_end");
  ZoneHopper& hopper = info.hopper;
  hopper.width = scene_number(file, *scene, "hopper.width");
  hopper.depth = scene_number(file, *scene, "hopper.depth");
  hopper.height = scene_number(file, *scene, "hopper.height");
  hopper.hopper_angle_deg = scene_number(file, *scene, "hopper.hopper_angle_deg");
  hopper.orifice_width = scene_number(file, *scene, "hopper.orifice_width");
  hopper.orifice_depth = scene_number(file, *scene, "hopper.orifice_depth");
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
                                        "complete run");
  }
}

}  // namespace polydem
