#include "polydem_post/text_file.hpp"

#include <fstream>
#include <system_error>

#include "polydem_post/errors.hpp"

namespace polydem {

void write_text_file(const std::filesystem::path& file, const std::string& text) {
  std::filesystem::path partial = file;
  partial += ".tmp";
  {
    std::ofstream out(partial, std::ios::binary);
    out << text;
    out.flush();
    if (!out) {
      std::error_code ignored;
      std::filesystem::remove(partial, ignored);
      throw RequestError(file.string() + ": cannot be written");
    }
  }
  std::error_code error;
  std::filesystem::rename(partial, file, error);
  if (error) {
    std::error_code ignored;
    std::filesystem::remove(partial, ignored);
    throw RequestError(file.string() + ": cannot be written (" + error.message() + ")");
  }
}

}  // namespace polydem
