#include "polydem_post/hopper_mass.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <string>

#include "polydem_post/errors.hpp"
#include "polydem_post/number_text.hpp"
#include "polydem_post/run_collection.hpp"

namespace polydem {

namespace {

// run.pvd carries times as text, which a writer may round; the frame's binary field value is exact.
// Only a disagreement far beyond rounding means the collection points at the wrong file.
constexpr double kPvdTimeRelativeTolerance = 1e-6;

void require_run_constant(const ParticleFrame& frame, const char* name, double value, double first) {
  if (value != first) {
    throw InputError(frame.file, std::string("field data '") + name + "' is " + shortest_text(value) +
                                     " but " + shortest_text(first) +
                                     " in the first frame; it is a run constant");
  }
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
    if (!std::filesystem::is_regular_file(entry.file)) {
      throw InputError(entry.file, "missing, but listed in " + collection.pvd.string());
    }
    const ParticleFrame frame = read_particle_frame(entry.file);
    if (std::abs(frame.time - entry.time) > kPvdTimeRelativeTolerance * std::max(1.0, std::abs(frame.time))) {
      throw InputError(frame.file, "field data time " + shortest_text(frame.time) +
                                       " s disagrees with its run.pvd timestep " + shortest_text(entry.time) +
                                       " s");
    }
    if (series.time.empty()) {
      series.initial_mass = frame.initial_mass;
      series.gate_open_end_time = frame.gate_open_end_time;
    } else {
      require_run_constant(frame, "initial_mass", frame.initial_mass, series.initial_mass);
      require_run_constant(frame, "gate_open_end_time", frame.gate_open_end_time, series.gate_open_end_time);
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
  std::ofstream stream(out);
  if (!stream) throw RequestError(out.string() + ": cannot be opened for writing");
  stream << "time_s,mass_in_hopper_kg,bodies_in_hopper\n";
  for (std::size_t i = 0; i < series.time.size(); ++i) {
    stream << shortest_text(series.time[i]) << ',' << shortest_text(series.mass_in_hopper[i]) << ','
           << series.bodies_in_hopper[i] << '\n';
  }
  stream.flush();
  if (!stream) throw RequestError(out.string() + ": writing failed");
}

}  // namespace polydem
