#include "study_tree.hpp"

#include "synthetic_run.hpp"

namespace polydem {

void write_tree_run(const std::filesystem::path& root, const TreeRun& r) {
  LinearDischarge run;
  run.bodies = r.bodies;
  run.body_mass = r.body_mass;
  run.frame_count = r.frame_count;
  const std::filesystem::path dir = root / r.name;
  write_linear_discharge_run(dir, run);
  SyntheticRunJson json;
  json.design = r.design;
  json.shape = r.shape;
  json.contact_points = r.contact_points;
  json.status = r.status;
  json.stop_reason = r.stop_reason;
  json.simulated_time = (r.frame_count - 1) * run.frame_dt;
  json.end_time = 2.0;
  json.initial_mass = r.bodies * r.body_mass;
  json.binary_hash = r.binary_hash;
  write_run_json(dir, json);
}

TableOptions synthetic_table_options() {
  TableOptions o;
  o.horizon = 2.0;
  o.window_length = 1.0;
  o.short_window_length = 0.5;
  return o;
}

}  // namespace polydem
