#include "polydem_post/hopper_mass.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>

#include "polydem_post/errors.hpp"
#include "polydem_post/number_text.hpp"
#include "polydem_post/run_collection.hpp"
#include "polydem_post/text_file.hpp"

namespace polydem {

namespace {

void require_run_constant(const ParticleFrame& frame, const char* name, double value, double first) {
  if (value != first) {
    throw InputError(frame.file, std::string("field data '") + name + "' is " + shortest_text(value) +
                                     " but " + shortest_text(first) +
                                     " in the first frame; it is a run constant");
  }
}

// The fill's mass so far: a pour (fill.pour) adds bodies, and their mass, after t = 0 and before the gate
// opens, so until then the field may grow from frame to frame; it never falls, and once the orifice is open
// it is a run constant. A frame of another run mixed in still shows as a change. The growth happened
// between the two frames, so it is judged by the frame before: with frames wider apart than the opening,
// the first frame after it may carry the last batch.
void require_initial_mass(const ParticleFrame& frame, double previous, double previous_time) {
  const bool pouring = previous_time < frame.gate_open_end_time;
  if (frame.initial_mass == previous || (pouring && frame.initial_mass > previous)) return;
  throw InputError(frame.file, "field data 'initial_mass' is " + shortest_text(frame.initial_mass) + " but " +
                                   shortest_text(previous) + " in the frame before; " +
                                   (pouring ? "it only grows (a pour adds bodies before the gate opens)"
                                            : "it is a run constant once the gate is open"));
}

}  // namespace

bool is_discharged(double center_z, double bounding_radius, double probe_floor_z) {
  return center_z < probe_floor_z - bounding_radius;
}

HopperContent hopper_content(const ParticleFrame& frame) {
  HopperContent content;
  for (std::size_t body = 0; body < frame.id.size(); ++body) {
    if (is_discharged(frame.center_z[body], frame.bounding_radius[body], frame.probe_floor_z)) continue;
    content.mass += frame.mass[body];
    ++content.bodies;
  }
  return content;
}

HopperSeries read_hopper_series(const std::filesystem::path& run_dir, UnfinishedRun unfinished) {
  const RunCollection collection = read_run_collection(run_dir, unfinished);
  HopperSeries series;
  series.run_dir = run_dir;
  series.unfinished = collection.unfinished;
  for (const FrameEntry& entry : collection.particle_frames) {
    require_listed_frame_exists(entry, collection);
    const ParticleFrame frame = read_particle_frame(entry.file);
    require_listed_frame_time(frame.file, frame.time, entry);
    if (series.time.empty()) {
      series.initial_mass = frame.initial_mass;
      series.gate_open_end_time = frame.gate_open_end_time;
    } else {
      require_run_constant(frame, "gate_open_end_time", frame.gate_open_end_time, series.gate_open_end_time);
      require_initial_mass(frame, series.initial_mass, series.time.back());
      series.initial_mass = frame.initial_mass;
      if (frame.time <= series.time.back()) {
        throw InputError(frame.file, "field data time " + shortest_text(frame.time) +
                                         " s is not after the previous frame's " +
                                         shortest_text(series.time.back()) + " s");
      }
    }
    const HopperContent content = hopper_content(frame);
    series.file.push_back(frame.file);
    series.time.push_back(frame.time);
    series.mass_in_hopper.push_back(content.mass);
    series.bodies_in_hopper.push_back(content.bodies);
  }
  return series;
}

void write_hopper_series_csv(const HopperSeries& series, const std::filesystem::path& out) {
  std::ostringstream csv;
  csv << "time_s,mass_in_hopper_kg,bodies_in_hopper\n";
  for (std::size_t i = 0; i < series.time.size(); ++i) {
    csv << shortest_text(series.time[i]) << ',' << shortest_text(series.mass_in_hopper[i]) << ','
        << series.bodies_in_hopper[i] << '\n';
  }
  write_text_file(out, csv.str());
}

}  // namespace polydem
