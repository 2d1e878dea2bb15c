// read_triangle_mesh refuses, naming the file and line, the hostile meshes on which VTK's readers crash or
// allocate gigabytes (the reproducers the fuzz targets found, fuzz/crashes/), and still reads the shipped
// meshes and the legitimate forms those guards must let through: v//n corners, texture coordinates that
// exist, a binary STL whose header starts with "solid".
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>

#include "polydem/error.hpp"
#include "polydem/mesh_file.hpp"

namespace polydem {
namespace {

namespace fs = std::filesystem;

const std::string kSource = POLYDEM_SOURCE_DIR;

std::string refusal(const std::string& path) {
  try {
    read_triangle_mesh(path);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

class MeshFile : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("polydem_mesh_file_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string write(const std::string& name, const std::string& bytes) const {
    const fs::path p = dir_ / name;
    std::ofstream(p, std::ios::binary) << bytes;
    return p.string();
  }
  // A binary STL of `triangles` facets of one triangle each, with this 80-byte header text, cut to
  // `cut` bytes fewer.
  std::string binary_stl(const std::string& header, std::uint32_t triangles, std::size_t cut = 0) const {
    std::string bytes(80, ' ');
    bytes.replace(0, header.size(), header);
    bytes.append(reinterpret_cast<const char*>(&triangles), 4);
    for (std::uint32_t t = 0; t < triangles; ++t) {
      const float facet[12] = {0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, static_cast<float>(t)};
      bytes.append(reinterpret_cast<const char*>(facet), sizeof facet);
      bytes.append(2, '\0');
    }
    bytes.resize(bytes.size() - cut);
    return write("mesh.stl", bytes);
  }
  fs::path dir_;
};

TEST_F(MeshFile, TheShippedMeshesRead) {
  for (const char* name : {"cube.obj", "ps1.obj", "ps2.obj"}) {
    const TriangleMesh mesh = read_triangle_mesh(kSource + "/meshes/" + name);
    EXPECT_GE(mesh.triangles.size(), 4u) << name;
  }
}

TEST_F(MeshFile, AnObjFaceWithoutItsVerticesIsRefusedBeforeVtkReadsIt) {
  const std::string path = kSource + "/fuzz/crashes/obj_mesh/vtk-segv-face-without-vertices.obj";
  EXPECT_EQ(refusal(path), path + ":1: face corner '1/1' refers to vertex (v) 1, but 0 are defined above it");
}

TEST_F(MeshFile, AnObjTextureIndexBeyondItsVtLinesIsRefused) {
  const std::string path = kSource + "/fuzz/crashes/obj_mesh/vtk-alloc-dealloc-mismatch.obj";
  EXPECT_NE(refusal(path).find("refers to texture coordinate (vt) 3, but 1 are defined above it"),
            std::string::npos)
      << refusal(path);
  const std::string normals = write("n.obj",
                                    "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nvn 0 0 1\n"
                                    "f 1//1 2//1 3//1\nf 1//1 2//1 4//2\n");
  EXPECT_EQ(refusal(normals),
            normals + ":7: face corner '4//2' refers to normal (vn) 2, but 1 are defined above it");
  const std::string negative = write("neg.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf -1 -2 -3\n");
  EXPECT_NE(refusal(negative).find(":4: face corner '-1' refers to vertex (v) -1"), std::string::npos)
      << refusal(negative);
}

// The fuzzer's second vtkOBJReader SEGV (fuzz/README.md, Findings): `f 37 4/ 38` in the PS1 mesh, a corner
// with a slash and nothing after it. Only v, v/t, v/t/n and v//n pass.
TEST_F(MeshFile, AnObjCornerThatIsNoneOfTheFourFormsIsRefused) {
  const std::string path = kSource + "/fuzz/crashes/obj_mesh/vtk-segv-corner-with-trailing-slash.obj";
  EXPECT_NE(refusal(path).find(":107: face corner '4/' is not of the form v, v/t, v/t/n or v//n"),
            std::string::npos)
      << refusal(path);
  const std::string vertices = "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvn 0 0 1\n";
  for (const std::string corner : {"2/", "2/1/", "2/1/1/1", "/1", "2//"}) {
    const std::string file = write("form.obj", vertices + "f 1 " + corner + " 3\n");
    EXPECT_EQ(refusal(file),
              file + ":6: face corner '" + corner + "' is not of the form v, v/t, v/t/n or v//n");
  }
}

// (VTK reads one corner form per file: a face in another form is skipped with a warning.)
TEST_F(MeshFile, ObjCornersThatExistRead) {
  const std::string vertices = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nvt 0 0\nvt 1 0\nvn 0 0 1\n";
  const std::string full = write("full.obj", vertices +
                                                 "f 1/1/1 3/2/1 2/1/1\nf 1/1/1 2/2/1 4/1/1\n"
                                                 "f 1/2/1 4/1/1 3/1/1\nf 2/1/1 3/1/1 4/2/1\n");
  EXPECT_EQ(read_triangle_mesh(full).triangles.size(), 4u);
  const std::string normals = write("normals.obj", vertices +
                                                       "f 1//1 3//1 2//1\nf 1//1 2//1 4//1\n"
                                                       "f 1//1 4//1 3//1\nf 2//1 3//1 4//1\n");
  EXPECT_EQ(read_triangle_mesh(normals).triangles.size(), 4u);
}

TEST_F(MeshFile, ABinaryStlShorterThanItsTriangleCountIsRefused) {
  const std::string path = kSource + "/fuzz/crashes/stl_mesh/vtk-binary-count-20GB.stl";
  EXPECT_NE(refusal(path).find(": binary STL file of 813 bytes, but its header claims"), std::string::npos)
      << refusal(path);
  const std::string cut = binary_stl("solid but binary", 4, 10);
  EXPECT_NE(
      refusal(cut).find("binary STL file of 274 bytes, but its header claims 4 triangles (84 + 50 x 4 = "
                        "284 bytes)"),
      std::string::npos)
      << refusal(cut);
}

TEST_F(MeshFile, ABinaryStlStartingWithSolidReads) {
  EXPECT_EQ(read_triangle_mesh(binary_stl("solid but binary", 4)).triangles.size(), 4u);
}

}  // namespace
}  // namespace polydem
