#include "polydem_post/particle_frame.hpp"

#include <cmath>
#include <string>
#include <string_view>
#include <unordered_map>

#include <vtkDataArray.h>
#include <vtkDataArraySelection.h>
#include <vtkExecutive.h>
#include <vtkFieldData.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkType.h>
#include <vtkUnstructuredGrid.h>
#include <vtkVariant.h>
#include <vtkXMLUnstructuredGridReader.h>

#include "polydem/output_contract.hpp"
#include "polydem_post/errors.hpp"
#include "polydem_post/number_text.hpp"
#include "polydem_post/vtk_error_capture.hpp"
#include "polydem_post/vtu_structure_check.hpp"

namespace polydem {

namespace {

std::string quoted(std::string_view name) {
  return "'" + std::string(name) + "'";
}

bool is_integer_type(int vtk_type) {
  switch (vtk_type) {
    case VTK_CHAR:
    case VTK_SIGNED_CHAR:
    case VTK_UNSIGNED_CHAR:
    case VTK_SHORT:
    case VTK_UNSIGNED_SHORT:
    case VTK_INT:
    case VTK_UNSIGNED_INT:
    case VTK_LONG:
    case VTK_UNSIGNED_LONG:
    case VTK_LONG_LONG:
    case VTK_UNSIGNED_LONG_LONG:
    case VTK_ID_TYPE:
      return true;
    default:
      return false;
  }
}

// A field-data value is a one-tuple, one-component numeric array. The contract writes Float64, but any
// numeric type is accepted: format_version in particular is an integer by nature and may come as Int32.
double field_value(const std::filesystem::path& file, vtkFieldData* fields, std::string_view name) {
  const std::string key(name);
  vtkAbstractArray* any = fields != nullptr ? fields->GetAbstractArray(key.c_str()) : nullptr;
  if (any == nullptr) throw InputError(file, "no field data array " + quoted(name));
  auto* array = vtkDataArray::SafeDownCast(any);
  if (array == nullptr) throw InputError(file, "field data " + quoted(name) + " is not numeric");
  if (array->GetNumberOfTuples() != 1 || array->GetNumberOfComponents() != 1) {
    throw InputError(file, "field data " + quoted(name) + " must hold exactly one value (it has " +
                               std::to_string(array->GetNumberOfTuples()) + " tuples of " +
                               std::to_string(array->GetNumberOfComponents()) + " components)");
  }
  const double value = array->GetComponent(0, 0);
  if (!std::isfinite(value)) throw InputError(file, "field data " + quoted(name) + " is not finite");
  return value;
}

vtkDataArray* point_array(const std::filesystem::path& file, vtkPointData* points, std::string_view name,
                          int components) {
  const std::string key(name);
  vtkAbstractArray* any = points->GetAbstractArray(key.c_str());
  if (any == nullptr) throw InputError(file, "no point array " + quoted(name));
  auto* array = vtkDataArray::SafeDownCast(any);
  if (array == nullptr) throw InputError(file, "point array " + quoted(name) + " is not numeric");
  if (array->GetNumberOfComponents() != components) {
    throw InputError(file, "point array " + quoted(name) + " has " +
                               std::to_string(array->GetNumberOfComponents()) + " components, expected " +
                               std::to_string(components));
  }
  return array;
}

double finite_point_value(const std::filesystem::path& file, vtkDataArray* array, vtkIdType point,
                          int component) {
  const double value = array->GetComponent(point, component);
  if (!std::isfinite(value)) {
    throw InputError(file,
                     "point " + std::to_string(point) + ": " + quoted(array->GetName()) + " is not finite");
  }
  return value;
}

void require_same(const std::filesystem::path& file, std::int64_t id, std::string_view name, double first,
                  double again) {
  // Body-level values are copies of one number, so they must agree bit for bit; a difference means
  // two bodies share an id, which would corrupt every per-body sum.
  if (first != again) {
    throw InputError(file, "body id " + std::to_string(id) + ": " + quoted(name) + " is " +
                               shortest_text(first) + " on one point and " + shortest_text(again) +
                               " on another; body-level values must repeat exactly");
  }
}

}  // namespace

ParticleFrame read_particle_frame(const std::filesystem::path& file) {
  if (!std::filesystem::is_regular_file(file)) throw InputError(file, "missing");
  const VtuStructureCheck structure(file);

  vtkNew<vtkXMLUnstructuredGridReader> reader;
  vtkNew<VtkErrorCapture> errors;
  reader->AddObserver(vtkCommand::ErrorEvent, errors);
  reader->SetReaderErrorObserver(errors);
  reader->SetParserErrorObserver(errors);
  // The pipeline also reports the failed request, as a multi-line dump of it.
  reader->GetExecutive()->AddObserver(vtkCommand::ErrorEvent, errors);
  reader->SetFileName(file.c_str());
  reader->UpdateInformation();
  if (errors->failed()) throw InputError(file, "not a readable VTU file: " + errors->message());
  structure.check_cell_offsets(reader->GetXMLParser());
  vtkDataArraySelection* selection = reader->GetPointDataArraySelection();
  selection->DisableAllArrays();
  for (const std::string_view name :
       {contract::kId, contract::kMass, contract::kCenter, contract::kBoundingRadius}) {
    selection->EnableArray(std::string(name).c_str());
  }
  reader->Update();
  vtkUnstructuredGrid* grid = reader->GetOutput();
  if (errors->failed() || grid == nullptr) {
    throw InputError(file, "not a readable VTU file: " + errors->message());
  }

  ParticleFrame frame;
  frame.file = file;
  vtkFieldData* fields = grid->GetFieldData();
  frame.time = field_value(file, fields, contract::kFieldTime);
  const double version = field_value(file, fields, contract::kFieldFormatVersion);
  if (version != std::floor(version) || version < contract::kOldestReadableFormatVersion ||
      version > contract::kFrameFormatVersion) {
    throw InputError(file, "format_version " + shortest_text(version) +
                               " is not supported (this polydem-post reads versions " +
                               std::to_string(contract::kOldestReadableFormatVersion) + " to " +
                               std::to_string(contract::kFrameFormatVersion) + ")");
  }
  frame.format_version = static_cast<int>(version);
  frame.probe_floor_z = field_value(file, fields, contract::kFieldProbeFloorZ);
  frame.initial_mass = field_value(file, fields, contract::kFieldInitialMass);
  frame.discharged_mass = field_value(file, fields, contract::kFieldDischargedMass);
  frame.gate_open_end_time = field_value(file, fields, contract::kFieldGateOpenEnd);

  const vtkIdType point_count = grid->GetNumberOfPoints();
  // A frame whose bodies have all left through the sink is valid and empty; a writer need not emit
  // zero-length arrays for it.
  if (point_count == 0) return frame;

  vtkPointData* points = grid->GetPointData();
  vtkDataArray* ids = point_array(file, points, contract::kId, 1);
  if (!is_integer_type(ids->GetDataType())) {
    throw InputError(file, "point array " + quoted(contract::kId) + " is " + ids->GetDataTypeAsString() +
                               ", expected an integer type (Int64)");
  }
  vtkDataArray* masses = point_array(file, points, contract::kMass, 1);
  vtkDataArray* centers = point_array(file, points, contract::kCenter, 3);
  vtkDataArray* radii = point_array(file, points, contract::kBoundingRadius, 1);
  for (vtkDataArray* array : {ids, masses, centers, radii}) {
    if (array->GetNumberOfTuples() != point_count) {
      throw InputError(file, "point array " + quoted(array->GetName()) + " has " +
                                 std::to_string(array->GetNumberOfTuples()) + " tuples for " +
                                 std::to_string(point_count) + " points");
    }
  }

  std::unordered_map<std::int64_t, std::size_t> body_of_id;
  body_of_id.reserve(static_cast<std::size_t>(point_count));
  for (vtkIdType point = 0; point < point_count; ++point) {
    // Through vtkVariant, because a 64-bit id does not survive the double that GetComponent returns.
    const std::int64_t id = ids->GetVariantValue(point).ToTypeInt64();
    const double mass = finite_point_value(file, masses, point, 0);
    // Only z enters the probe, but a non-finite x or y means the body's state is garbage all the same.
    finite_point_value(file, centers, point, 0);
    finite_point_value(file, centers, point, 1);
    const double center_z = finite_point_value(file, centers, point, 2);
    const double bounding_radius = finite_point_value(file, radii, point, 0);
    if (mass < 0.0 || bounding_radius < 0.0) {
      throw InputError(file, "point " + std::to_string(point) + " (body id " + std::to_string(id) +
                                 "): negative " + (mass < 0.0 ? "mass" : "bounding_radius"));
    }
    const auto [entry, inserted] = body_of_id.try_emplace(id, frame.id.size());
    if (inserted) {
      frame.id.push_back(id);
      frame.mass.push_back(mass);
      frame.center_z.push_back(center_z);
      frame.bounding_radius.push_back(bounding_radius);
      continue;
    }
    const std::size_t body = entry->second;
    require_same(file, id, contract::kMass, frame.mass[body], mass);
    require_same(file, id, contract::kCenter, frame.center_z[body], center_z);
    require_same(file, id, contract::kBoundingRadius, frame.bounding_radius[body], bounding_radius);
  }
  return frame;
}

}  // namespace polydem
