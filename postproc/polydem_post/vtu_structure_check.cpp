#include "polydem_post/vtu_structure_check.hpp"

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <initializer_list>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <vtkNew.h>
#include <vtkType.h>
#include <vtkXMLDataElement.h>
#include <vtkXMLDataParser.h>

#include "polydem_post/errors.hpp"
#include "polydem_post/number_text.hpp"
#include "polydem_post/vtk_error_capture.hpp"

namespace polydem {

namespace {

// Elements (values, or bytes of compressed data) per byte of file that no real file exceeds.
constexpr std::uint64_t kMaxElementsPerByte = 1100;
constexpr int kMaxDepth = 16;

struct ArrayType {
  std::string_view name;
  int word_bytes;  // 0: variable (strings)
};
constexpr std::array<ArrayType, 11> kArrayTypes = {{{"Int8", 1},
                                                    {"UInt8", 1},
                                                    {"Int16", 2},
                                                    {"UInt16", 2},
                                                    {"Int32", 4},
                                                    {"UInt32", 4},
                                                    {"Int64", 8},
                                                    {"UInt64", 8},
                                                    {"Float32", 4},
                                                    {"Float64", 8},
                                                    {"String", 0}}};

std::string_view attribute(vtkXMLDataElement* element, const char* name) {
  const char* value = element->GetAttribute(name);
  return value != nullptr ? std::string_view(value) : std::string_view();
}

// Reads the binary header words of an array's data: raw bytes or base64 text, from a byte offset.
class HeaderReader {
 public:
  HeaderReader(std::ifstream& in, std::uint64_t position, bool base64, int word_bytes, bool big_endian)
      : in_(in), base64_(base64), word_bytes_(word_bytes), big_endian_(big_endian) {
    in_.clear();
    in_.seekg(static_cast<std::streamoff>(position));
  }

  std::optional<std::uint64_t> next_word() {
    std::array<unsigned char, 8> bytes{};
    for (int i = 0; i < word_bytes_; ++i) {
      const std::optional<unsigned char> byte = next_byte();
      if (!byte) return std::nullopt;
      bytes[static_cast<std::size_t>(i)] = *byte;
    }
    std::uint64_t value = 0;
    for (int i = 0; i < word_bytes_; ++i) {
      const int k = big_endian_ ? i : word_bytes_ - 1 - i;
      value = (value << 8) | bytes[static_cast<std::size_t>(k)];
    }
    return value;
  }

 private:
  std::optional<unsigned char> next_byte() {
    if (!base64_) {
      const int c = in_.get();
      if (c == std::char_traits<char>::eof()) return std::nullopt;
      return static_cast<unsigned char>(c);
    }
    while (pending_bits_ < 8) {
      const int c = in_.get();
      if (c == std::char_traits<char>::eof() || c == '=' || c == '<') return std::nullopt;
      const int sextet = base64_value(static_cast<char>(c));
      if (sextet < 0) {
        if (c == ' ' || c == '\n' || c == '\r' || c == '\t') continue;
        return std::nullopt;
      }
      pending_ = (pending_ << 6) | static_cast<std::uint32_t>(sextet);
      pending_bits_ += 6;
    }
    pending_bits_ -= 8;
    return static_cast<unsigned char>((pending_ >> pending_bits_) & 0xffu);
  }

  static int base64_value(char c) {
    if (c >= 'A' && c <= 'Z') return c - 'A';
    if (c >= 'a' && c <= 'z') return c - 'a' + 26;
    if (c >= '0' && c <= '9') return c - '0' + 52;
    if (c == '+') return 62;
    if (c == '/') return 63;
    return -1;
  }

  std::ifstream& in_;
  bool base64_;
  int word_bytes_;
  bool big_endian_;
  std::uint32_t pending_ = 0;
  int pending_bits_ = 0;
};

class StructureParser {
 public:
  explicit StructureParser(const std::filesystem::path& file)
      : file_(file), file_size_(std::max<std::uintmax_t>(std::filesystem::file_size(file), 1)) {}

  // What the reader's pass needs to know afterwards.
  struct Summary {
    std::int64_t cells = 0;
    int version_major = 0;
    std::uint64_t connectivity_capacity = 0;  // elements the connectivity array holds at most
  };

  Summary run() {
    vtkNew<vtkXMLDataParser> parser;
    vtkNew<VtkErrorCapture> errors;
    parser->AddObserver(vtkCommand::ErrorEvent, errors);
    parser->SetFileName(file_.c_str());
    if (parser->Parse() == 0 || errors->failed()) {
      throw InputError(file_, "not a readable VTU file: " +
                                  (errors->failed() ? errors->message() : std::string("XML parse failed")));
    }
    vtkXMLDataElement* root = parser->GetRootElement();
    if (root == nullptr || std::string_view(root->GetName()) != "VTKFile" ||
        attribute(root, "type") != "UnstructuredGrid") {
      throw InputError(file_, "not a VTU file (expected <VTKFile type=\"UnstructuredGrid\">)");
    }
    require_one_of(root, "byte_order", {"LittleEndian", "BigEndian"});
    require_one_of(root, "header_type", {"UInt32", "UInt64"});
    require_one_of(root, "compressor",
                   {"vtkZLibDataCompressor", "vtkLZ4DataCompressor", "vtkLZMADataCompressor"});
    big_endian_ = attribute(root, "byte_order") == "BigEndian";
    header_word_bytes_ = attribute(root, "header_type") == "UInt64" ? 8 : 4;
    compressed_ = root->GetAttribute("compressor") != nullptr;

    vtkXMLDataElement* grid = root->FindNestedElementWithName("UnstructuredGrid");
    if (grid == nullptr) throw InputError(file_, "has no <UnstructuredGrid> element");
    int pieces = 0;
    for (int i = 0; i < grid->GetNumberOfNestedElements(); ++i)
      pieces += std::string_view(grid->GetNestedElement(i)->GetName()) == "Piece" ? 1 : 0;
    if (pieces != 1) {
      throw InputError(file_, "has " + std::to_string(pieces) + " <Piece> elements; a frame has exactly one");
    }
    if (vtkXMLDataElement* appended = root->FindNestedElementWithName("AppendedData")) {
      require_one_of(appended, "encoding", {"raw", "base64"});
      appended_position_ = parser->GetAppendedDataPosition();
      appended_base64_ = attribute(appended, "encoding") == "base64";
    }
    stream_.open(file_, std::ios::binary);
    if (!stream_) throw InputError(file_, "cannot be opened");
    const std::string_view version = attribute(root, "version");
    summary_.version_major = static_cast<int>(parse_int64(version.substr(0, version.find('.'))).value_or(0));
    check_element(root, 0);
    summary_.cells = std::max<std::int64_t>(cells_, 0);
    return summary_;
  }

 private:
  std::uint64_t capacity() const { return kMaxElementsPerByte * file_size_; }

  std::string where(vtkXMLDataElement* element) const {
    const char* name = element->GetAttribute("Name");
    return "<" + std::string(element->GetName()) +
           (name != nullptr ? " Name=\"" + std::string(name) + "\"" : std::string()) + ">";
  }

  void require_one_of(vtkXMLDataElement* element, const char* name,
                      std::initializer_list<std::string_view> allowed) const {
    const char* value = element->GetAttribute(name);
    if (value == nullptr ||
        std::find(allowed.begin(), allowed.end(), std::string_view(value)) != allowed.end())
      return;
    throw InputError(file_, where(element) + ": " + name + "=\"" + value + "\" is not supported");
  }

  // A count attribute: absent (-1) or a whole number from `minimum` up to what the file can hold.
  std::int64_t count(vtkXMLDataElement* element, const char* name, std::int64_t minimum) const {
    const char* text = element->GetAttribute(name);
    if (text == nullptr) return -1;
    const auto value = parse_int64(text);
    if (!value || *value < minimum || static_cast<std::uint64_t>(*value) > capacity()) {
      throw InputError(file_,
                       where(element) + ": " + name + "=\"" + text + "\" is not a count this file can hold");
    }
    return *value;
  }

  [[noreturn]] void bad_header(vtkXMLDataElement* element, const std::string& what) const {
    throw InputError(file_, where(element) + ": binary data header " + what);
  }

  // Where the array's binary data (header first) starts, and whether it is base64 text.
  std::pair<std::uint64_t, bool> data_start(vtkXMLDataElement* element) {
    if (attribute(element, "format") == "appended") {
      if (appended_position_ < 0)
        throw InputError(file_, where(element) + ": appended data, but no <AppendedData>");
      const std::int64_t offset = count(element, "offset", 0);
      if (offset < 0) throw InputError(file_, where(element) + ": appended data without an offset");
      return {static_cast<std::uint64_t>(appended_position_) + static_cast<std::uint64_t>(offset),
              appended_base64_};
    }
    // Inline binary: base64 text after the element's start tag (quoted attribute values may hold '>').
    stream_.clear();
    stream_.seekg(static_cast<std::streamoff>(element->GetXMLByteIndex()));
    char quote = 0;
    for (int c = stream_.get(); c != std::char_traits<char>::eof(); c = stream_.get()) {
      if (quote != 0) {
        if (c == quote) quote = 0;
      } else if (c == '"' || c == '\'') {
        quote = static_cast<char>(c);
      } else if (c == '>') {
        return {static_cast<std::uint64_t>(stream_.tellg()), true};
      }
    }
    throw InputError(file_, where(element) + ": the start tag does not end");
  }

  // declared_bytes: the array's size in bytes when the XML states it, or nullopt. Returns the size the
  // header gives, in bytes.
  std::uint64_t check_binary_header(vtkXMLDataElement* element, std::optional<std::uint64_t> declared_bytes) {
    const auto [start, base64] = data_start(element);
    HeaderReader header(stream_, start, base64, header_word_bytes_, big_endian_);
    auto word = [&](const char* what) {
      const std::optional<std::uint64_t> value = header.next_word();
      if (!value) bad_header(element, std::string("ends before its ") + what + " (file truncated?)");
      return *value;
    };
    std::uint64_t total = 0;         // uncompressed bytes the header describes
    std::uint64_t payload = 0;       // bytes of data after the header
    std::uint64_t header_words = 1;  // the header's own length
    if (!compressed_) {
      total = word("byte count");
      payload = total;
    } else {
      const std::uint64_t blocks = word("block count");
      const std::uint64_t block_size = word("block size");
      const std::uint64_t last_size = word("last block size");
      if (blocks > file_size_) bad_header(element, "lists " + std::to_string(blocks) + " blocks");
      header_words = 3 + blocks;
      if (blocks > 0) {
        if (block_size == 0 || block_size > capacity() || last_size > block_size)
          bad_header(element, "gives block sizes " + std::to_string(block_size) + " and " +
                                  std::to_string(last_size) + " bytes");
        const std::uint64_t last = last_size == 0 ? block_size : last_size;
        if ((blocks - 1) > (capacity() - last) / block_size)
          bad_header(element, "describes more data than the file can hold");
        total = (blocks - 1) * block_size + last;
      }
      for (std::uint64_t b = 0; b < blocks; ++b) {
        const std::uint64_t size = word("compressed block sizes");
        if (size > file_size_ || payload > file_size_)
          bad_header(element, "gives a compressed block larger than the file");
        payload += size;
      }
    }
    if (total > capacity()) bad_header(element, "describes more data than the file can hold");
    if (declared_bytes && total != *declared_bytes) {
      bad_header(element, "describes " + std::to_string(total) + " bytes, but the array's counts give " +
                              std::to_string(*declared_bytes));
    }
    // Raw data lies byte for byte in the file, so its end must too: a truncated frame fails here.
    if (!base64) {
      const std::uint64_t end =
          start + header_words * static_cast<std::uint64_t>(header_word_bytes_) + payload;
      if (payload > file_size_ || end > file_size_) {
        throw InputError(file_, where(element) + ": its data runs past the end of the file (truncated?)");
      }
    }
    return total;
  }

  // Returns the most elements (values) the array can hold: exactly what a binary header gives, or for
  // ASCII one per two bytes of file (a digit and a separator).
  std::uint64_t check_data_array(vtkXMLDataElement* element, std::int64_t section_tuples) {
    require_one_of(element, "format", {"ascii", "binary", "appended"});
    const std::string_view type = attribute(element, "type");
    const auto known = std::find_if(kArrayTypes.begin(), kArrayTypes.end(),
                                    [&](const ArrayType& t) { return t.name == type; });
    if (known == kArrayTypes.end()) {
      throw InputError(file_, where(element) + ": type \"" + std::string(type) +
                                  "\" is not a VTK array type this reader accepts");
    }
    const std::int64_t components = std::max<std::int64_t>(count(element, "NumberOfComponents", 1), 1);
    const std::int64_t stated_tuples = count(element, "NumberOfTuples", 0);
    const std::int64_t tuples = stated_tuples >= 0 ? stated_tuples : section_tuples;
    const bool ascii = attribute(element, "format") == "ascii" || attribute(element, "format").empty();
    const std::uint64_t limit = ascii ? file_size_ / 2 + 1 : capacity();
    std::optional<std::uint64_t> declared_bytes;
    if (tuples >= 0) {
      const auto elements = static_cast<std::uint64_t>(components);
      if (tuples > 0 && elements > limit / static_cast<std::uint64_t>(tuples)) {
        throw InputError(file_, where(element) + ": " + std::to_string(tuples) + " tuples of " +
                                    std::to_string(components) + " components cannot fit in this file");
      }
      if (known->word_bytes > 0)
        declared_bytes =
            static_cast<std::uint64_t>(tuples) * elements * static_cast<std::uint64_t>(known->word_bytes);
    }
    if (ascii) return limit;
    const std::uint64_t bytes = check_binary_header(element, declared_bytes);
    return known->word_bytes > 0 ? bytes / static_cast<std::uint64_t>(known->word_bytes) : bytes;
  }

  // VTK reads every child of a data section as an array, whatever its element name. In the attribute
  // sections it keys arrays by name: a nameless array, or two of one name, leaves it reading into an
  // array it never made (a null pointer; found by fuzzing, two "angular_velocity" in <CellData>).
  void check_section(vtkXMLDataElement* section, std::int64_t tuples) {
    const std::string_view section_name = section->GetName();
    const bool cells = section_name == "Cells";
    const bool named =
        section_name == "PointData" || section_name == "CellData" || section_name == "FieldData";
    std::vector<std::string_view> names;
    for (int i = 0; i < section->GetNumberOfNestedElements(); ++i) {
      vtkXMLDataElement* array = section->GetNestedElement(i);
      if (std::string_view(array->GetName()) != "DataArray") {
        throw InputError(file_, "<" + std::string(section->GetName()) + "> holds a <" + array->GetName() +
                                    "> element; only <DataArray> elements belong there");
      }
      if (named) {
        const char* array_name = array->GetAttribute("Name");
        if (array_name == nullptr || *array_name == '\0')
          throw InputError(file_, "<" + std::string(section_name) + "> holds a DataArray without a Name");
        if (std::find(names.begin(), names.end(), std::string_view(array_name)) != names.end()) {
          throw InputError(file_,
                           "<" + std::string(section_name) + "> holds two arrays named '" + array_name + "'");
        }
        names.emplace_back(array_name);
      }
      // Cells: offsets and types have one entry per cell; connectivity and faces their own lengths.
      const std::string_view name = attribute(array, "Name");
      const std::uint64_t capacity = check_data_array(array, !cells                                   ? tuples
                                                             : (name == "offsets" || name == "types") ? cells_
                                                                                                      : -1);
      if (cells && name == "connectivity") summary_.connectivity_capacity = capacity;
    }
  }

  void check_element(vtkXMLDataElement* element, int depth) {
    if (depth > kMaxDepth) throw InputError(file_, "XML nested deeper than a VTU file is");
    const std::string_view name = element->GetName();
    if (name == "Piece") {
      points_ = count(element, "NumberOfPoints", 0);
      cells_ = count(element, "NumberOfCells", 0);
      if (points_ < 0 || cells_ < 0)
        throw InputError(file_, "<Piece> needs NumberOfPoints and NumberOfCells");
    } else if (name == "FieldData") {
      return check_section(element, -1);
    } else if (name == "PointData" || name == "Points") {
      return check_section(element, points_);
    } else if (name == "CellData") {
      return check_section(element, cells_);
    } else if (name == "Cells") {
      return check_section(element, -1);
    }
    for (int i = 0; i < element->GetNumberOfNestedElements(); ++i)
      check_element(element->GetNestedElement(i), depth + 1);
  }

  const std::filesystem::path& file_;
  std::uint64_t file_size_;
  std::ifstream stream_;
  bool big_endian_ = false;
  int header_word_bytes_ = 4;
  bool compressed_ = false;
  std::int64_t appended_position_ = -1;
  bool appended_base64_ = false;
  std::int64_t points_ = -1;
  std::int64_t cells_ = -1;
  Summary summary_;
};

// One element of an integer array, read through the reader's own parser (which decodes and
// decompresses), or nullopt.
std::optional<std::int64_t> integer_at(vtkXMLDataParser* parser, vtkXMLDataElement* array,
                                       std::uint64_t index) {
  int type = 0;
  if (array->GetWordTypeAttribute("type", type) == 0) return std::nullopt;
  std::array<unsigned char, 8> word{};
  if (parser->GetWordTypeSize(type) > word.size()) return std::nullopt;
  const std::string_view format = attribute(array, "format");
  std::size_t read = 0;
  if (format == "appended") {
    vtkTypeInt64 offset = 0;
    if (array->GetScalarAttribute("offset", offset) == 0) return std::nullopt;
    read = parser->ReadAppendedData(offset, word.data(), index, 1, type);
  } else {
    read = parser->ReadInlineData(array, format == "binary" ? 0 : 1, word.data(), index, 1, type);
  }
  if (read != 1) return std::nullopt;
  const auto as = [&](auto value) {
    std::memcpy(&value, word.data(), sizeof value);
    return static_cast<std::int64_t>(value);
  };
  switch (type) {
    case VTK_TYPE_INT8:
      return as(std::int8_t{});
    case VTK_TYPE_UINT8:
      return as(std::uint8_t{});
    case VTK_TYPE_INT16:
      return as(std::int16_t{});
    case VTK_TYPE_UINT16:
      return as(std::uint16_t{});
    case VTK_TYPE_INT32:
      return as(std::int32_t{});
    case VTK_TYPE_UINT32:
      return as(std::uint32_t{});
    case VTK_TYPE_INT64:
      return as(std::int64_t{});
    case VTK_TYPE_UINT64: {
      const std::uint64_t value = static_cast<std::uint64_t>(as(std::uint64_t{}));
      if (value > static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max())) return std::nullopt;
      return static_cast<std::int64_t>(value);
    }
    default:
      return std::nullopt;  // offsets of a floating type
  }
}

vtkXMLDataElement* nested(vtkXMLDataElement* element, std::initializer_list<const char*> path) {
  for (const char* name : path) {
    if (element == nullptr) return nullptr;
    element = element->FindNestedElementWithName(name);
  }
  return element;
}

}  // namespace

struct VtuStructureCheck::Summary {
  StructureParser::Summary data;
};

VtuStructureCheck::VtuStructureCheck(const std::filesystem::path& file)
    : file_(file), summary_(std::make_unique<Summary>(Summary{StructureParser(file).run()})) {}

VtuStructureCheck::~VtuStructureCheck() = default;

void VtuStructureCheck::check_cell_offsets(vtkXMLDataParser* parser) const {
  const StructureParser::Summary& s = summary_->data;
  if (s.cells == 0 || parser == nullptr) return;
  vtkXMLDataElement* cells = nested(parser->GetRootElement(), {"UnstructuredGrid", "Piece", "Cells"});
  vtkXMLDataElement* offsets = nullptr;
  for (int i = 0; cells != nullptr && i < cells->GetNumberOfNestedElements(); ++i) {
    if (attribute(cells->GetNestedElement(i), "Name") == "offsets") offsets = cells->GetNestedElement(i);
  }
  if (offsets == nullptr) throw InputError(file_, "<Cells> has no offsets array");
  std::ifstream stream(file_, std::ios::binary);
  parser->SetStream(&stream);
  // Files of format 2 and later start their offsets with a 0, one more entry than cells.
  const std::uint64_t last = static_cast<std::uint64_t>(s.cells) - (s.version_major >= 2 ? 0 : 1);
  const std::optional<std::int64_t> end = integer_at(parser, offsets, last);
  parser->SetStream(nullptr);
  if (!end)
    throw InputError(file_, "<DataArray Name=\"offsets\">: its last entry cannot be read as an integer");
  if (*end < 0 || static_cast<std::uint64_t>(*end) > s.connectivity_capacity) {
    throw InputError(file_, "<DataArray Name=\"offsets\">: the cells end at connectivity entry " +
                                std::to_string(*end) + ", but the connectivity array holds " +
                                std::to_string(s.connectivity_capacity));
  }
}

}  // namespace polydem
