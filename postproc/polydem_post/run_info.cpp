#include "polydem_post/run_info.hpp"

#include <fstream>

#include "polydem/output_contract.hpp"
#include "polydem_post/errors.hpp"
#include "polydem_post/number_text.hpp"

namespace polydem {

namespace {

using Json = nlohmann::json;

const char* kind(const Json& value) {
  return value.is_null() ? "null" : value.type_name();
}

const Json& field(const Json& object, const std::string& key, const std::filesystem::path& file) {
  const auto it = object.find(key);
  if (it == object.end()) throw InputError(file, "lacks '" + key + "'");
  return *it;
}

std::string text_field(const Json& object, const std::string& key, const std::filesystem::path& file) {
  const Json& value = field(object, key, file);
  if (!value.is_string()) throw InputError(file, "'" + key + "' is " + kind(value) + ", expected a string");
  return value.get<std::string>();
}

double number_field(const Json& object, const std::string& key, const std::filesystem::path& file) {
  const Json& value = field(object, key, file);
  if (!value.is_number()) throw InputError(file, "'" + key + "' is " + kind(value) + ", expected a number");
  return value.get<double>();
}

}  // namespace

double RunInfo::scene_number(const std::string& key) const {
  const Json& scene = field(json, "scene", file);
  const Json& value = field(scene, key, file);
  if (value.is_number()) return value.get<double>();
  // Version 1 wrote every scene value as a string.
  if (value.is_string()) {
    if (const auto number = parse_double(value.get<std::string>())) return *number;
  }
  throw InputError(file, "scene value '" + key + "' is " +
                             (value.is_string() ? "'" + value.get<std::string>() + "'" : kind(value)) +
                             ", expected a number");
}

std::string RunInfo::scene_text(const std::string& key) const {
  const Json& scene = field(json, "scene", file);
  const Json& value = field(scene, key, file);
  if (value.is_string()) return value.get<std::string>();
  if (value.is_number_integer()) return std::to_string(value.get<long long>());
  throw InputError(file, "scene value '" + key + "' is " + kind(value) + ", expected text");
}

RunInfo read_run_info(const std::filesystem::path& run_dir) {
  RunInfo info;
  info.file = run_dir / contract::kRunJsonName;
  std::ifstream in(info.file);
  if (!in) throw InputError(info.file, "missing (not a polydem run directory, or the run never started)");
  try {
    info.json = Json::parse(in);
  } catch (const Json::parse_error& error) {
    throw InputError(info.file, std::string("not valid JSON: ") + error.what());
  }
  if (!info.json.is_object()) throw InputError(info.file, "is not a JSON object");
  const Json& j = info.json;
  if (j.contains("run_json_version"))
    info.version = static_cast<int>(number_field(j, "run_json_version", info.file));
  info.status = text_field(j, "status", info.file);
  info.simulated_time = number_field(j, "simulated_time_s", info.file);
  if (info.version >= 2 && info.status == "finished") {
    info.stop_reason = text_field(field(j, "stop", info.file), "reason", info.file);
  }
  info.end_time = info.scene_number("time.end_time");
  info.design = static_cast<int>(info.scene_number("hopper.design"));
  info.shape = info.scene_text("particles.shape");
  info.contact_points = info.scene_text("polyhedra.contact_points");
  info.gate_open_start = info.scene_number("hopper.gate_open_start");
  info.gate_open_end = info.scene_number("hopper.gate_open_end");
  info.initial_mass = number_field(j, "initial_mass_kg", info.file);
  if (const auto p = j.find("provenance"); p != j.end() && p->is_object()) {
    info.input_hash = p->value("input_hash", "");
    info.binary_hash = p->value("binary_hash", "");
  }
  info.polydem_version = j.value("polydem_version", "");
  if (const auto w = j.find("wall_seconds"); w != j.end() && w->is_number())
    info.wall_seconds = w->get<double>();
  if (const auto t = j.find("threads"); t != j.end() && t->is_number()) info.threads = t->get<int>();
  return info;
}

}  // namespace polydem
