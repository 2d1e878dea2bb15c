#include "fuzz_input.hpp"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <system_error>

namespace polydem::fuzz {

namespace {

// Removes the directory at normal exit (libFuzzer ends a finished run through exit()).
class ScratchDirectory {
 public:
  ScratchDirectory()
      : path_(std::filesystem::path("/dev/shm") / ("polydem-fuzz-" + std::to_string(::getpid()))) {
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~ScratchDirectory() {
    std::error_code ignored;
    std::filesystem::remove_all(path_, ignored);
  }
  ScratchDirectory(const ScratchDirectory&) = delete;
  ScratchDirectory& operator=(const ScratchDirectory&) = delete;

  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

}  // namespace

const std::filesystem::path& scratch_directory() {
  static const ScratchDirectory directory;
  return directory.path();
}

std::filesystem::path write_input(const std::filesystem::path& relative, const std::uint8_t* data,
                                  std::size_t size) {
  const std::filesystem::path file = scratch_directory() / relative;
  std::filesystem::create_directories(file.parent_path());
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  out.close();
  fuzz_check(static_cast<bool>(out), "cannot write the input to " + file.string());
  return file;
}

std::string_view as_text(const std::uint8_t* data, std::size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

void fuzz_check(bool ok, std::string_view what) {
  if (ok) return;
  std::fprintf(stderr, "fuzz_check failed: %.*s\n", static_cast<int>(what.size()), what.data());
  std::abort();
}

}  // namespace polydem::fuzz
