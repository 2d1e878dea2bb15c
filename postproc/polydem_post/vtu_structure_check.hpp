// A VTU file's structure, checked before VTK's reader is given it. VTK 9.2's XML reader trusts what it
// parses, and fuzzing it (fuzz/particle_frame_fuzzer.cpp) found three ways a damaged frame takes the whole
// process down instead of failing the read:
//   - a DataArray whose `type` VTK does not know becomes a null array that the reader dereferences
//     (a segmentation fault, found with one flipped byte: type="Float08");
//   - sizes are allocated as declared before any data is read: NumberOfPoints, NumberOfTuples, and for
//     compressed data the block sizes in each array's binary header (3.2 GB asked for by a 7 kB frame);
//   - a cell offset is trusted as the connectivity array's length: an offset of 3e10 in a 7 kB frame is
//     an allocation that fails and aborts the process (SIGABRT, also in release builds).
// So the XML is parsed once on its own, without the data (the parser stops at the appended data, so this
// costs a fraction of the decoding), every array's type, format, counts and compression header are checked
// against the file, and only then does the reader see it. The cell offsets are data, decoded: they are
// checked after the reader's information pass, through its parser, before it reads the cells.
//
// Sizes are bounded by the file: no compressor VTK offers packs more than about a thousand bytes into one
// (zlib's limit is 1032:1), so an array declaring more than 1100 elements per byte of file, or a
// compressed header whose blocks add up to more than the array, is damage, not data. An ASCII array holds
// at most one value per two bytes (a digit and a separator).
#pragma once

#include <filesystem>
#include <memory>

class vtkXMLDataParser;

namespace polydem {

class VtuStructureCheck {
 public:
  // Throws InputError naming the file (and the element at fault) for XML that does not parse, a root
  // other than <VTKFile type="UnstructuredGrid">, a byte order, header type or compressor VTK does not
  // have, other than one <Piece>, a data section holding anything but DataArrays, a DataArray of an
  // unknown type or format, a count that is not a whole number or does not fit the file, appended data
  // without an offset, or a binary header that does not describe the array.
  explicit VtuStructureCheck(const std::filesystem::path& file);
  ~VtuStructureCheck();
  VtuStructureCheck(const VtuStructureCheck&) = delete;
  VtuStructureCheck& operator=(const VtuStructureCheck&) = delete;

  // `parser`: the reader's, after its information pass (it holds the compressor). Throws InputError when
  // the cells' last offset cannot be read or lies beyond the connectivity array.
  void check_cell_offsets(vtkXMLDataParser* parser) const;

 private:
  struct Summary;
  std::filesystem::path file_;
  std::unique_ptr<Summary> summary_;
};

}  // namespace polydem
