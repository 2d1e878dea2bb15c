// Every output file is written under a temporary name in its final directory (NAME.tmp) and renamed into
// place, so a run killed at any moment leaves either the previous complete file or the new complete one,
// plus at most a stray NAME.tmp that no reader opens. rename(2) within one directory is atomic; nothing
// is fsync'ed, because the failure we guard against is the process dying (SIGKILL, a full disk), not the
// machine: the kernel's page cache survives the process.
//
// A write that fails (no space left, the file-size limit, a directory that became unwritable) throws
// OutputError naming the file and the system's reason, after removing the temporary: nothing half-written
// stays. The CLI maps OutputError to its own exit code, distinct from bad input and from a bug.
#pragma once

#include <filesystem>
#include <functional>
#include <stdexcept>
#include <string>

namespace polydem {

class OutputError : public std::runtime_error {
 public:
  // "PATH: REASON: strerror(error_number)", without the last part when error_number is 0.
  OutputError(const std::filesystem::path& path, const std::string& reason, int error_number = 0);
  int error_number() const { return error_number_; }

 private:
  int error_number_;
};

// A file being written under its temporary name. commit() renames it into place; a StagedFile destroyed
// uncommitted removes the temporary. Several staged files committed one after another make the window in
// which only some of them are in place as short as a few rename calls (the frame writer's use).
class StagedFile {
 public:
  explicit StagedFile(std::filesystem::path path);
  ~StagedFile();
  StagedFile(const StagedFile&) = delete;
  StagedFile& operator=(const StagedFile&) = delete;

  const std::filesystem::path& path() const { return path_; }
  const std::filesystem::path& temp_path() const { return temp_; }
  // Writes content to the temporary (throws OutputError).
  void write_text(const std::string& content) const;
  void commit();  // throws OutputError

 private:
  std::filesystem::path path_;
  std::filesystem::path temp_;
  bool committed_ = false;
};

// Calls write(temp_path), then renames temp_path to path. Exceptions from write pass through (the
// temporary is removed); a failed rename throws OutputError.
void write_atomically(const std::filesystem::path& path,
                      const std::function<void(const std::filesystem::path& temp_path)>& write);

// Convenience for text content; write errors throw OutputError with the system's reason.
void write_text_atomically(const std::filesystem::path& path, const std::string& content);

}  // namespace polydem
