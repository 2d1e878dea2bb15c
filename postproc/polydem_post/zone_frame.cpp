#include "polydem_post/zone_frame.hpp"

#include <cmath>
#include <string>
#include <string_view>
#include <unordered_map>

#include <vtkDataArray.h>
#include <vtkExecutive.h>
#include <vtkFieldData.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkVariant.h>
#include <vtkXMLUnstructuredGridReader.h>

#include "polydem/output_contract.hpp"
#include "polydem_post/errors.hpp"
#include "polydem_post/number_text.hpp"
#include "polydem_post/vtk_error_capture.hpp"

namespace polydem {

namespace {

std::string quoted(std::string_view name) {
  return "'" + std::string(name) + "'";
}

double field_value(const std::filesystem::path& file, vtkFieldData* fields, std::string_view name) {
  const std::string key(name);
  auto* array =
      fields != nullptr ? vtkDataArray::SafeDownCast(fields->GetAbstractArray(key.c_str())) : nullptr;
  if (array == nullptr) throw InputError(file, "no numeric field data array " + quoted(name));
  if (array->GetNumberOfTuples() != 1 || array->GetNumberOfComponents() != 1) {
    throw InputError(file, "field data " + quoted(name) + " must hold exactly one value");
  }
  const double value = array->GetComponent(0, 0);
  if (!std::isfinite(value)) throw InputError(file, "field data " + quoted(name) + " is not finite");
  return value;
}

vtkDataArray* point_array(const std::filesystem::path& file, vtkPointData* points, std::string_view name,
                          int components, vtkIdType count) {
  const std::string key(name);
  auto* array = vtkDataArray::SafeDownCast(points->GetAbstractArray(key.c_str()));
  if (array == nullptr) throw InputError(file, "no numeric point array " + quoted(name));
  if (array->GetNumberOfComponents() != components || array->GetNumberOfTuples() != count) {
    throw InputError(file, "point array " + quoted(name) + " has " +
                               std::to_string(array->GetNumberOfTuples()) + " tuples of " +
                               std::to_string(array->GetNumberOfComponents()) + " components, expected " +
                               std::to_string(count) + " of " + std::to_string(components));
  }
  return array;
}

template <std::size_t N>
std::array<double, N> finite_tuple(const std::filesystem::path& file, vtkDataArray* array, vtkIdType point) {
  std::array<double, N> value{};
  for (std::size_t c = 0; c < N; ++c) {
    value[c] = array->GetComponent(point, static_cast<int>(c));
    if (!std::isfinite(value[c])) {
      throw InputError(file,
                       "point " + std::to_string(point) + ": " + quoted(array->GetName()) + " is not finite");
    }
  }
  return value;
}

}  // namespace

ZoneFrame read_zone_frame(const std::filesystem::path& file) {
  if (!std::filesystem::is_regular_file(file)) throw InputError(file, "missing");
  vtkNew<vtkXMLUnstructuredGridReader> reader;
  vtkNew<VtkErrorCapture> errors;
  reader->AddObserver(vtkCommand::ErrorEvent, errors);
  reader->SetReaderErrorObserver(errors);
  reader->SetParserErrorObserver(errors);
  reader->GetExecutive()->AddObserver(vtkCommand::ErrorEvent, errors);
  reader->SetFileName(file.c_str());
  reader->Update();
  vtkUnstructuredGrid* output = reader->GetOutput();
  if (errors->failed() || output == nullptr) {
    throw InputError(file, "not a readable VTU file: " + errors->message());
  }

  ZoneFrame frame;
  frame.file = file;
  frame.grid = vtkSmartPointer<vtkUnstructuredGrid>::New();
  frame.grid->ShallowCopy(output);
  vtkFieldData* fields = frame.grid->GetFieldData();
  frame.time = field_value(file, fields, contract::kFieldTime);
  frame.probe_floor_z = field_value(file, fields, contract::kFieldProbeFloorZ);
  frame.gate_open_end_time = field_value(file, fields, contract::kFieldGateOpenEnd);

  const vtkIdType count = frame.grid->GetNumberOfPoints();
  if (count == 0) return frame;
  vtkPointData* points = frame.grid->GetPointData();
  vtkDataArray* ids = point_array(file, points, contract::kId, 1, count);
  vtkDataArray* masses = point_array(file, points, contract::kMass, 1, count);
  vtkDataArray* radii = point_array(file, points, contract::kBoundingRadius, 1, count);
  vtkDataArray* centers = point_array(file, points, contract::kCenter, 3, count);
  vtkDataArray* velocities = point_array(file, points, contract::kVelocity, 3, count);

  std::unordered_map<std::int64_t, std::size_t> body_of_id;
  body_of_id.reserve(static_cast<std::size_t>(count));
  frame.body_of_point.resize(static_cast<std::size_t>(count));
  for (vtkIdType point = 0; point < count; ++point) {
    // Through vtkVariant: a 64-bit id does not survive the double GetComponent returns.
    const std::int64_t id = ids->GetVariantValue(point).ToTypeInt64();
    const double mass = finite_tuple<1>(file, masses, point)[0];
    const double radius = finite_tuple<1>(file, radii, point)[0];
    const auto center = finite_tuple<3>(file, centers, point);
    const auto velocity = finite_tuple<3>(file, velocities, point);
    if (mass < 0.0 || radius < 0.0) {
      throw InputError(file, "point " + std::to_string(point) + " (body id " + std::to_string(id) +
                                 "): negative mass or bounding_radius");
    }
    const auto [entry, inserted] = body_of_id.try_emplace(id, frame.id.size());
    frame.body_of_point[static_cast<std::size_t>(point)] = entry->second;
    if (inserted) {
      frame.id.push_back(id);
      frame.mass.push_back(mass);
      frame.bounding_radius.push_back(radius);
      frame.center.push_back(center);
      frame.velocity.push_back(velocity);
      continue;
    }
    // Body-level values are copies of one number on every point of the body; a difference means two
    // bodies share an id.
    const std::size_t body = entry->second;
    if (frame.mass[body] != mass || frame.bounding_radius[body] != radius || frame.center[body] != center ||
        frame.velocity[body] != velocity) {
      throw InputError(file, "body id " + std::to_string(id) +
                                 ": mass, bounding_radius, center or velocity differ between its points; "
                                 "body-level values must repeat exactly");
    }
  }
  return frame;
}

ZoneFrame read_listed_zone_frame(const FrameEntry& entry, const RunCollection& collection) {
  require_listed_frame_exists(entry, collection);
  ZoneFrame frame = read_zone_frame(entry.file);
  require_listed_frame_time(frame.file, frame.time, entry);
  return frame;
}

}  // namespace polydem
