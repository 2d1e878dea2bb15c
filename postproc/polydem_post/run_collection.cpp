#include "polydem_post/run_collection.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include <unistd.h>
#include <vtkNew.h>
#include <vtkXMLDataElement.h>
#include <vtkXMLDataParser.h>
#include <nlohmann/json.hpp>

#include "polydem/output_contract.hpp"
#include "polydem/process_record.hpp"
#include "polydem_post/errors.hpp"
#include "polydem_post/number_text.hpp"
#include "polydem_post/time_window.hpp"
#include "polydem_post/vtk_error_capture.hpp"

namespace polydem {

namespace {

std::string required_attribute(const std::filesystem::path& pvd, vtkXMLDataElement* element, int index,
                               const char* name) {
  const char* value = element->GetAttribute(name);
  if (value == nullptr) {
    throw InputError(pvd, "DataSet " + std::to_string(index + 1) + " has no '" + name + "' attribute");
  }
  return value;
}

std::string data_set(int index) {
  return "DataSet " + std::to_string(index + 1);
}

// A run directory is self-contained: the solver names its frames relative to it. A path that leaves it
// (absolute, or climbing out with "..") points at another run's files, which is how frames of two runs
// end up in one collection; nothing downstream could tell them apart.
std::filesystem::path frame_path(const std::filesystem::path& pvd, const std::filesystem::path& run_dir,
                                 int index, const std::string& text) {
  const std::filesystem::path file = std::filesystem::path(text).lexically_normal();
  if (text.empty() || file.is_absolute() || file.has_root_name() || file.empty() || *file.begin() == ".." ||
      file.filename().empty()) {
    throw InputError(pvd, data_set(index) + " lists '" + text +
                              "', which is not a file inside the run directory; a run lists only its own "
                              "frames, by names relative to its run.pvd");
  }
  const std::filesystem::path resolved = run_dir / file;
  if (!std::filesystem::is_regular_file(resolved)) {
    throw InputError(
        pvd, data_set(index) + " lists " + text + ", which does not exist (" + resolved.string() + ")");
  }
  return resolved;
}

// The frame number in particles_NNNNNN.vtu, or nullopt for any other name.
std::optional<std::int64_t> frame_number(const std::filesystem::path& file) {
  const std::string name = file.filename().string();
  const std::string_view prefix = contract::kParticlesPrefix;
  constexpr std::string_view kExtension = ".vtu";
  if (name.size() <= prefix.size() + kExtension.size() || name.rfind(prefix, 0) != 0 ||
      name.compare(name.size() - kExtension.size(), kExtension.size(), kExtension) != 0) {
    return std::nullopt;
  }
  const std::string digits = name.substr(prefix.size(), name.size() - prefix.size() - kExtension.size());
  if (!std::all_of(digits.begin(), digits.end(), [](unsigned char c) { return c >= '0' && c <= '9'; }))
    return std::nullopt;
  return parse_int64(digits);
}

// What run.json's "process" record says about the writer of a run that says "running".
std::string liveness(const nlohmann::json& j) {
  const auto updated = j.find("updated_at_utc");
  const std::string when =
      updated != j.end() && updated->is_string() ? ", last updated " + updated->get<std::string>() : "";
  const auto p = j.find("process");
  if (p == j.end() || !p->is_object() || !p->contains("pid") || !(*p)["pid"].is_number_integer())
    return "killed or still running: run.json names no process" + when;
  const long long pid = (*p)["pid"].get<long long>();
  const std::string host = p->value("host", "");
  const std::string boot_id = p->value("boot_id", "");
  const std::string ticks = p->value("start_ticks", "");
  char here[256] = {};
  if (gethostname(here, sizeof here - 1) != 0) here[0] = '\0';
  const std::string who = "process " + std::to_string(pid) + " on " + (host.empty() ? "?" : host);
  if (host != here || boot_id.empty() || boot_id != first_line_of("/proc/sys/kernel/random/boot_id"))
    return who + when + ", another machine or an earlier boot: cannot tell from here whether it still runs";
  if (!ticks.empty() && process_start_ticks("/proc/" + std::to_string(pid) + "/stat") == ticks)
    return who + " is still running" + when;
  return who + " is gone: the run was killed" + when;
}

// Only what the finish check needs: run.json's status, and the rest of the file for the message. A
// run.json that read_run_info would refuse for a missing scene key is still a run that says whether it
// finished; the readers that need those keys (the study, zones) check them.
struct RunStatus {
  std::filesystem::path file;
  std::string status;
  nlohmann::json json;
};

RunStatus read_run_status(const std::filesystem::path& run_dir) {
  RunStatus run;
  run.file = run_dir / contract::kRunJsonName;
  std::ifstream in(run.file);
  if (!in) throw InputError(run.file, "cannot be read");
  try {
    run.json = nlohmann::json::parse(in);
  } catch (const nlohmann::json::parse_error& error) {
    throw InputError(run.file, std::string("not valid JSON: ") + error.what());
  }
  const auto status = run.json.is_object() ? run.json.find("status") : run.json.end();
  if (!run.json.is_object() || status == run.json.end() || !status->is_string())
    throw InputError(run.file, "has no \"status\" string");
  run.status = status->get<std::string>();
  return run;
}

std::string unfinished_text(const RunStatus& run) {
  if (run.status == "finished") return "";
  std::string message = "the run has not finished: status '" + run.status + "'";
  const nlohmann::json& j = run.json;
  if (run.status == "running") {
    message += " (" + liveness(j) + ")";
  } else if (run.status == "interrupted") {
    const auto i = j.find("interrupted");
    const std::string signal =
        i != j.end() && i->is_object() && i->contains("signal") && (*i)["signal"].is_string()
            ? (*i)["signal"].get<std::string>()
            : "a signal";
    message += " (stopped by " + signal + ")";
  } else if (const auto e = j.find("error"); e != j.end() && e->is_string()) {
    message += " (" + e->get<std::string>() + ")";
  }
  const auto time = j.find("simulated_time_s");
  if (time != j.end() && time->is_number()) {
    message += " at t = " + shortest_text(time->get<double>()) + " s";
    const auto scene = j.find("scene");
    if (scene != j.end() && scene->is_object()) {
      const auto end = scene->find("time.end_time");
      if (end != scene->end() && end->is_number())
        message += " of " + shortest_text(end->get<double>()) + " s";
    }
  }
  return message;
}

}  // namespace

std::string unfinished_run_message(const std::filesystem::path& run_dir) {
  const std::string text = unfinished_text(read_run_status(run_dir));
  return text.empty() ? text : run_dir.string() + ": " + text;
}

RunCollection read_run_collection(const std::filesystem::path& run_dir, UnfinishedRun unfinished) {
  RunCollection collection;
  if (std::filesystem::is_regular_file(run_dir / contract::kRunJsonName)) {
    const RunStatus run = read_run_status(run_dir);
    collection.status = run.status;
    const std::string text = unfinished_text(run);
    if (!text.empty()) collection.unfinished = run_dir.string() + ": " + text;
    if (!text.empty() && unfinished == UnfinishedRun::kRefuse) {
      throw InputError(
          run.file, text + "; its frames end where it stopped (pass --allow-unfinished to read them anyway)");
    }
  }
  collection.pvd = run_dir / contract::kPvdName;
  const std::filesystem::path& pvd = collection.pvd;
  if (!std::filesystem::is_directory(run_dir)) throw InputError(run_dir, "is not a directory");
  if (!std::filesystem::is_regular_file(pvd)) {
    throw InputError(pvd, "missing; a run directory holds the run.pvd the solver writes");
  }

  vtkNew<vtkXMLDataParser> parser;
  vtkNew<VtkErrorCapture> errors;
  parser->AddObserver(vtkCommand::ErrorEvent, errors);
  parser->SetFileName(pvd.c_str());
  if (parser->Parse() == 0 || errors->failed()) {
    throw InputError(pvd, "is not readable XML: " + (errors->failed() ? errors->message() : "parse failed"));
  }
  vtkXMLDataElement* root = parser->GetRootElement();
  const char* type = root != nullptr ? root->GetAttribute("type") : nullptr;
  if (root == nullptr || std::string_view(root->GetName()) != "VTKFile" || type == nullptr ||
      std::string_view(type) != "Collection") {
    throw InputError(pvd, "is not a VTK collection (expected <VTKFile type=\"Collection\">)");
  }
  vtkXMLDataElement* list = root->FindNestedElementWithName("Collection");
  if (list == nullptr) throw InputError(pvd, "has no <Collection> element");

  std::vector<std::int64_t> numbers;  // frame number of each particle frame, in collection order
  for (int i = 0; i < list->GetNumberOfNestedElements(); ++i) {
    vtkXMLDataElement* element = list->GetNestedElement(i);
    if (std::string_view(element->GetName()) != "DataSet") continue;
    const std::string time_text = required_attribute(pvd, element, i, "timestep");
    const std::string part_text = required_attribute(pvd, element, i, "part");
    const std::string file_text = required_attribute(pvd, element, i, "file");
    const auto time = parse_double(time_text);
    const auto part = parse_int64(part_text);
    if (!time || !std::isfinite(*time))
      throw InputError(pvd, data_set(i) + ": timestep '" + time_text + "' is not a finite number");
    if (!part) throw InputError(pvd, data_set(i) + ": part '" + part_text + "' is not an integer");
    const std::filesystem::path file = frame_path(pvd, run_dir, i, file_text);
    if (*part != contract::kPvdParticlesPart) continue;
    const std::optional<std::int64_t> number = frame_number(file);
    if (!number) {
      throw InputError(pvd, data_set(i) + " lists " + file_text +
                                " as a particle frame; the solver names them " +
                                std::string(contract::kParticlesPrefix) + "NNNNNN.vtu");
    }
    collection.particle_frames.push_back(FrameEntry{*time, file});
    numbers.push_back(*number);
  }

  auto& frames = collection.particle_frames;
  if (frames.empty()) throw InputError(pvd, "lists no particle frames (DataSet part=\"0\")");
  std::vector<std::size_t> order(frames.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return frames[a].time < frames[b].time; });
  std::vector<FrameEntry> sorted;
  sorted.reserve(frames.size());
  for (std::size_t k = 0; k < order.size(); ++k) {
    const FrameEntry& frame = frames[order[k]];
    if (k > 0) {
      const FrameEntry& previous = sorted.back();
      if (same_time(previous.time, frame.time)) {
        throw InputError(pvd, "lists two particle frames at t = " + shortest_text(frame.time) + " s (" +
                                  previous.file.filename().string() + " and " +
                                  frame.file.filename().string() + ")");
      }
      // The solver numbers frames in the order it writes them; numbers that do not rise with time mean
      // the collection was put together from more than one run, or edited.
      if (numbers[order[k]] <= numbers[order[k - 1]]) {
        throw InputError(pvd, "lists " + frame.file.filename().string() +
                                  " at t = " + shortest_text(frame.time) + " s after " +
                                  previous.file.filename().string() +
                                  " at t = " + shortest_text(previous.time) +
                                  " s; frame numbers must rise with time (frames of two runs mixed?)");
      }
    }
    sorted.push_back(frame);
  }
  frames = std::move(sorted);
  return collection;
}

void require_listed_frame_exists(const FrameEntry& entry, const RunCollection& collection) {
  if (!std::filesystem::is_regular_file(entry.file)) {
    throw InputError(entry.file, "missing, but listed in " + collection.pvd.string());
  }
}

void require_listed_frame_time(const std::filesystem::path& frame_file, double field_time,
                               const FrameEntry& entry) {
  constexpr double kPvdTimeRelativeTolerance = 1e-6;
  if (std::abs(field_time - entry.time) > kPvdTimeRelativeTolerance * std::max(1.0, std::abs(field_time))) {
    throw InputError(frame_file, "field data time " + shortest_text(field_time) +
                                     " s disagrees with its run.pvd timestep " + shortest_text(entry.time) +
                                     " s");
  }
}

}  // namespace polydem
