#include "polydem/mesh_file.hpp"

#include <vtkCellArray.h>
#include <vtkNew.h>
#include <vtkOBJReader.h>
#include <vtkPolyData.h>
#include <vtkSTLReader.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "polydem/error.hpp"

namespace polydem {

TriangleMesh read_triangle_mesh(const std::string& path, double scale) {
  if (!std::filesystem::is_regular_file(path)) throw InputError(path + ": mesh file not found");
  if (!(scale > 0.0) || !std::isfinite(scale)) throw InputError(path + ": mesh scale must be positive");
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  vtkSmartPointer<vtkPolyData> poly;
  if (ext == ".stl") {
    vtkNew<vtkSTLReader> reader;
    // The STL reader merges points by default; callers weld themselves with a stated tolerance.
    reader->MergingOff();
    reader->SetFileName(path.c_str());
    reader->Update();
    poly = reader->GetOutput();
  } else if (ext == ".obj") {
    vtkNew<vtkOBJReader> reader;
    reader->SetFileName(path.c_str());
    reader->Update();
    poly = reader->GetOutput();
  } else {
    throw InputError(path + ": unsupported mesh format '" + ext + "', expected .stl or .obj");
  }
  if (poly == nullptr || poly->GetNumberOfPolys() == 0) throw InputError(path + ": no faces could be read");
  TriangleMesh mesh;
  for (vtkIdType i = 0; i < poly->GetNumberOfPoints(); ++i) {
    double p[3];
    poly->GetPoint(i, p);
    mesh.vertices.emplace_back(scale * p[0], scale * p[1], scale * p[2]);
  }
  vtkCellArray* polys = poly->GetPolys();
  polys->InitTraversal();
  vtkIdType count = 0;
  const vtkIdType* ids = nullptr;
  for (int face = 0; polys->GetNextCell(count, ids); ++face) {
    if (count < 3)
      throw InputError(path + ": face " + std::to_string(face) + " has only " + std::to_string(count) +
                       " corners");
    for (vtkIdType k = 1; k + 1 < count; ++k)
      mesh.triangles.push_back(
          {static_cast<int>(ids[0]), static_cast<int>(ids[k]), static_cast<int>(ids[k + 1])});
  }
  return mesh;
}

}  // namespace polydem
