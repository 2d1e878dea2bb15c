#include "polydem/run.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "polydem/atomic_file.hpp"
#include "polydem/error.hpp"
#include "polydem/frame_writer.hpp"
#include "polydem/output_contract.hpp"

#ifndef POLYDEM_VERSION
#define POLYDEM_VERSION "unknown"
#endif

namespace polydem {

namespace {

namespace fs = std::filesystem;

std::string json_string(const std::string& s) {
  std::string out = "\"";
  for (char ch : s) {
    switch (ch) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\t':
        out += "\\t";
        break;
      default:
        if (static_cast<unsigned char>(ch) < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", ch);
          out += buf;
        } else {
          out += ch;
        }
    }
  }
  return out + "\"";
}

bool is_run_file(const fs::path& p) {
  const std::string name = p.filename().string();
  auto starts = [&](std::string_view prefix) { return name.rfind(prefix, 0) == 0; };
  return name == contract::kPvdName || name == contract::kMassCsvName || name == contract::kRunJsonName ||
         ((starts(contract::kParticlesPrefix) || starts(contract::kWallsPrefix)) &&
          (p.extension() == ".vtu" || p.extension() == ".tmp"));
}

class MassRecord {
 public:
  void add(const Solver& solver) {
    const HopperMass m = solver.hopper_mass();
    char row[160];
    std::snprintf(row, sizeof row, "%.12g,%.15f,%.15f,%lld,%lld\n", solver.world().time,
                  ng_to_kg(m.in_hopper_ng), ng_to_kg(m.discharged_ng),
                  static_cast<long long>(m.bodies_in_hopper), static_cast<long long>(m.bodies_discharged));
    rows_ += row;
    last_step_ = solver.world().step;
  }
  std::int64_t last_step() const { return last_step_; }
  void save(const fs::path& dir) const {
    write_text_atomically(dir / contract::kMassCsvName, std::string(contract::kMassCsvHeader) + "\n" + rows_);
  }

 private:
  std::string rows_;
  std::int64_t last_step_ = -1;
};

std::string format_duration(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "--";
  const long long s = std::llround(seconds);
  char buf[32];
  if (s >= 3600)
    std::snprintf(buf, sizeof buf, "%lldh%02lldm", s / 3600, (s / 60) % 60);
  else if (s >= 60)
    std::snprintf(buf, sizeof buf, "%lldm%02llds", s / 60, s % 60);
  else
    std::snprintf(buf, sizeof buf, "%llds", s);
  return buf;
}

void write_run_json(const fs::path& dir, const Solver& solver, const RunOptions& options, const RunSummary& s,
                    const std::string& status, const std::string& error) {
  const Scene& scene = solver.scene();
  std::ostringstream j;
  j.precision(12);
  j << "{\n";
  j << "  \"polydem_version\": " << json_string(POLYDEM_VERSION) << ",\n";
  j << "  \"status\": " << json_string(status) << ",\n";
  if (!error.empty()) j << "  \"error\": " << json_string(error) << ",\n";
  j << "  \"scene_file\": " << json_string(scene.source) << ",\n";
  j << "  \"command_line\": " << json_string(options.command_line) << ",\n";
  j << "  \"threads\": " << solver.threads() << ",\n";
  j << "  \"time_step_s\": " << scene.time_step << ",\n";
  j << "  \"shortest_contact_s\": " << solver.shortest_contact_time() << ",\n";
  j << "  \"steps\": " << s.steps << ",\n";
  j << "  \"simulated_time_s\": " << solver.world().time << ",\n";
  j << "  \"wall_seconds\": " << s.wall_seconds << ",\n";
  j << "  \"particle_steps_per_second\": " << (s.wall_seconds > 0 ? s.body_steps / s.wall_seconds : 0.0)
    << ",\n";
  j << "  \"state_hash\": " << json_string(hash_hex(s.state_hash)) << ",\n";
  j << "  \"bodies_initial\": " << scene.bodies.size() << ",\n";
  j << "  \"bodies_final\": " << solver.world().body_count() << ",\n";
  j << "  \"initial_mass_kg\": " << ng_to_kg(solver.world().initial_mass_ng) << ",\n";
  j << "  \"mass_in_hopper_kg\": " << ng_to_kg(s.final_mass.in_hopper_ng) << ",\n";
  j << "  \"discharged_mass_kg\": " << ng_to_kg(s.final_mass.discharged_ng) << ",\n";
  j << "  \"frames\": " << s.frames << ",\n";
  j << "  \"profile_s\": " << solver.profile().json() << ",\n";
  for (const auto& [name, work] : {std::pair{"polyhedron_pairs", solver.polyhedron_pair_work()},
                                   std::pair{"polyhedron_walls", solver.polyhedron_wall_work()}}) {
    j << "  \"" << name << "\": {\"candidates\": " << work.candidates
      << ", \"plane_queries\": " << work.plane_queries << ", \"touching\": " << work.touching
      << ", \"contact_points\": " << work.contact_points << "},\n";
  }
  j << "  \"scene\": {";
  for (std::size_t k = 0; k < scene.resolved.size(); ++k) {
    j << (k ? ",\n    " : "\n    ") << json_string(scene.resolved[k].first) << ": "
      << json_string(scene.resolved[k].second);
  }
  j << "\n  }\n}\n";
  write_text_atomically(dir / contract::kRunJsonName, j.str());
}

}  // namespace

std::string hash_hex(std::uint64_t hash) {
  char buf[20];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(hash));
  return buf;
}

void prepare_output_directory(const fs::path& directory, bool overwrite) {
  if (fs::exists(directory)) {
    if (!fs::is_directory(directory))
      throw InputError(directory.string() + ": output path exists and is not a directory");
    std::vector<fs::path> earlier;
    for (const auto& entry : fs::directory_iterator(directory)) {
      if (is_run_file(entry.path())) earlier.push_back(entry.path());
    }
    if (!earlier.empty()) {
      if (!overwrite)
        throw InputError(directory.string() + ": holds an earlier run (" +
                         earlier.front().filename().string() +
                         ", ...); choose another --out or pass --overwrite");
      for (const fs::path& p : earlier) fs::remove(p);
    }
  }
  fs::create_directories(directory);
}

RunSummary run(Solver& solver, const RunOptions& options, std::ostream& log) {
  using clock = std::chrono::steady_clock;
  const Scene& scene = solver.scene();
  const double dt = scene.time_step;
  const std::int64_t total_steps = std::llround(scene.end_time / dt);
  const std::int64_t frame_every = std::max<std::int64_t>(1, std::llround(scene.output.frame_interval / dt));
  const std::int64_t mass_every = std::max<std::int64_t>(1, std::llround(scene.output.mass_interval / dt));
  const fs::path& dir = options.output_directory;

  FrameWriter frames(dir);
  MassRecord mass;
  RunSummary summary;
  const auto start = clock::now();
  auto last_progress = start;

  auto write_frame = [&] {
    StageTimer t(solver.profile().output);
    frames.write(solver);
    mass.save(dir);
  };
  auto finish = [&](const std::string& status, const std::string& error) {
    summary.wall_seconds = std::chrono::duration<double>(clock::now() - start).count();
    summary.state_hash = solver.state_hash();
    summary.frames = frames.frames_written();
    summary.final_mass = solver.hopper_mass();
    if (mass.last_step() != solver.world().step) mass.add(solver);
    mass.save(dir);
    write_run_json(dir, solver, options, summary, status, error);
  };

  write_run_json(dir, solver, options, summary, "running", "");
  mass.add(solver);
  write_frame();
  try {
    while (solver.world().step < total_steps) {
      summary.body_steps += static_cast<double>(solver.world().body_count());
      solver.step();
      ++summary.steps;
      const std::int64_t k = solver.world().step;
      if (k % mass_every == 0 || k % frame_every == 0) {
        StageTimer t(solver.profile().output);
        mass.add(solver);
      }
      if (k % frame_every == 0 || k == total_steps) write_frame();
      if (options.progress && (k & 255) == 0) {
        const auto now = clock::now();
        if (now - last_progress > std::chrono::milliseconds(500)) {
          last_progress = now;
          const double elapsed = std::chrono::duration<double>(now - start).count();
          const double rate = static_cast<double>(summary.steps) / elapsed;
          const HopperMass m = solver.hopper_mass();
          char line[200];
          std::snprintf(
              line, sizeof line,
              "\r  t = %7.3f / %.3f s | %8.0f steps/s | %6zu bodies | in hopper %7.3f kg | ETA %-8s",
              solver.world().time, scene.end_time, rate, solver.world().body_count(),
              ng_to_kg(m.in_hopper_ng), format_duration((total_steps - k) / rate).c_str());
          log << line << std::flush;
        }
      }
    }
  } catch (const SimulationError& e) {
    if (options.progress) log << "\n";
    finish("failed", e.what());
    throw;
  }
  if (options.progress) log << "\r" << std::string(110, ' ') << "\r";
  finish("finished", "");
  return summary;
}

}  // namespace polydem
