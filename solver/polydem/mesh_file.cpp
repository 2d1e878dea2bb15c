#include "polydem/mesh_file.hpp"

#include <vtkCellArray.h>
#include <vtkNew.h>
#include <vtkOBJReader.h>
#include <vtkPolyData.h>
#include <vtkSTLReader.h>

#include <vtksys/SystemTools.hxx>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string_view>
#include <vector>

#include "polydem/error.hpp"

namespace polydem {

namespace {

// VTK 9.2's readers trust what a file claims, so a few hostile files crash them or make them allocate
// gigabytes (fuzz/README.md, Findings). These guards refuse such files, naming the line, before VTK
// opens them.

// vtkOBJReader reads through a null pointer for a face corner v/t/n whose texture or normal index has no
// vt or vn line (`f 1/1` in a file without vertices; `f 1/3/1` with one vt frees with the wrong
// deallocator). Every corner index must refer to a line above it, 1..count (OBJ's negative indices,
// counted back, are refused too: our meshes do not use them, and it is not known what VTK does with them).
void check_obj_face_indices(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text_stream;
  text_stream << in.rdbuf();
  const std::string text = text_stream.str();
  long counts[3] = {0, 0, 0};  // v, vt, vn lines so far
  const char* kinds[3] = {"vertex (v)", "texture coordinate (vt)", "normal (vn)"};
  std::size_t start = 0;
  for (int line_number = 1; start < text.size(); ++line_number) {
    const std::size_t end = std::min(text.find('\n', start), text.size());
    std::string_view line(text.data() + start, end - start);
    start = end + 1;
    const std::size_t first = line.find_first_not_of(" \t\r");
    if (first == std::string_view::npos) continue;
    line.remove_prefix(first);
    const std::string_view keyword = line.substr(0, line.find_first_of(" \t\r"));
    if (keyword == "v") ++counts[0];
    if (keyword == "vt") ++counts[1];
    if (keyword == "vn") ++counts[2];
    if (keyword != "f") continue;
    line.remove_prefix(1);
    while (true) {
      const std::size_t at = line.find_first_not_of(" \t\r");
      if (at == std::string_view::npos) break;
      line.remove_prefix(at);
      const std::string_view corner = line.substr(0, line.find_first_of(" \t\r"));
      line.remove_prefix(corner.size());
      // The four forms OBJ has: v, v/t, v/t/n, v//n. Anything else (a trailing slash as in `4/`, a
      // fourth part) VTK reads past the end of its arrays.
      std::vector<std::string> parts;
      for (std::size_t from = 0;;) {
        const std::size_t slash = std::min(corner.find('/', from), corner.size());
        parts.emplace_back(corner.substr(from, slash - from));
        if (slash == corner.size()) break;
        from = slash + 1;
      }
      const bool form = parts.size() <= 3 && !parts[0].empty() && !parts.back().empty();
      if (!form)
        throw InputError(path + ":" + std::to_string(line_number) + ": face corner '" + std::string(corner) +
                         "' is not of the form v, v/t, v/t/n or v//n");
      for (std::size_t part = 0; part < parts.size(); ++part) {
        const std::string& index = parts[part];
        if (index.empty()) continue;  // v//n: no texture coordinate
        char* end_of_number = nullptr;
        const long k = std::strtol(index.c_str(), &end_of_number, 10);
        const bool number = *end_of_number == '\0';
        if (!number || k < 1 || k > counts[part])
          throw InputError(path + ":" + std::to_string(line_number) + ": face corner '" +
                           std::string(corner) + "' refers to " + kinds[part] + " " + index + ", but " +
                           std::to_string(counts[part]) + " are defined above it");
      }
    }
  }
}

// vtkSTLReader takes a file for binary when vtksys finds it is not text (whatever its first word: a
// binary file may start with "solid"), and then allocates the triangle count of the header before reading.
// Such a file must hold the 84-byte header and 50 bytes per triangle it claims.
void check_binary_stl_size(const std::string& path) {
  if (vtksys::SystemTools::DetectFileType(path.c_str()) == vtksys::SystemTools::FileTypeText) return;
  const std::uintmax_t size = std::filesystem::file_size(path);
  std::uint32_t triangles = 0;
  if (size >= 84) {
    std::ifstream in(path, std::ios::binary);
    unsigned char count[4] = {0, 0, 0, 0};
    in.seekg(80);
    in.read(reinterpret_cast<char*>(count), 4);
    triangles = count[0] | count[1] << 8 | count[2] << 16 | static_cast<std::uint32_t>(count[3]) << 24;
  }
  if (size < 84 || 84 + 50 * static_cast<std::uintmax_t>(triangles) > size)
    throw InputError(path + ": binary STL file of " + std::to_string(size) +
                     " bytes, but its header claims " + std::to_string(triangles) + " triangles (84 + 50 x " +
                     std::to_string(triangles) + " = " +
                     std::to_string(84 + 50 * static_cast<std::uintmax_t>(triangles)) +
                     " bytes): truncated or not an STL file");
}

}  // namespace

TriangleMesh read_triangle_mesh(const std::string& path, double scale) {
  if (!std::filesystem::is_regular_file(path)) throw InputError(path + ": mesh file not found");
  if (!(scale > 0.0) || !std::isfinite(scale)) throw InputError(path + ": mesh scale must be positive");
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  vtkSmartPointer<vtkPolyData> poly;
  if (ext == ".stl") {
    check_binary_stl_size(path);
    vtkNew<vtkSTLReader> reader;
    // The STL reader merges points by default; callers weld themselves with a stated tolerance.
    reader->MergingOff();
    reader->SetFileName(path.c_str());
    reader->Update();
    poly = reader->GetOutput();
  } else if (ext == ".obj") {
    check_obj_face_indices(path);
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
