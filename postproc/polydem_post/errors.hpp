// Failures of postproc, split by whose fault they are, because the CLI maps each to its own exit code:
// an InputError means the run directory is missing something or holds a corrupt file (exit 2); a
// RequestError means the options ask for something the data cannot answer, such as a fit window with too
// few frames (exit 1). A disagreement between frames and mass.csv is a result, not an exception.
#pragma once

#include <cstddef>
#include <filesystem>
#include <stdexcept>
#include <string>

namespace polydem {

class InputError : public std::runtime_error {
 public:
  // The message reads "FILE: WHAT", or "FILE:LINE: WHAT" when a line is known, like a compiler's.
  InputError(const std::filesystem::path& file, const std::string& what);
  InputError(const std::filesystem::path& file, std::size_t line, const std::string& what);

  const std::filesystem::path& file() const { return file_; }

 private:
  std::filesystem::path file_;
};

class RequestError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace polydem
