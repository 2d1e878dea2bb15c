#include "polydem/atomic_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <system_error>

namespace polydem {

namespace {

std::string describe(const std::filesystem::path& path, const std::string& reason, int error_number) {
  std::string text = path.string() + ": " + reason;
  if (error_number != 0) text += ": " + std::string(std::strerror(error_number));
  return text;
}

}  // namespace

OutputError::OutputError(const std::filesystem::path& path, const std::string& reason, int error_number)
    : std::runtime_error(describe(path, reason, error_number)), error_number_(error_number) {}

StagedFile::StagedFile(std::filesystem::path path) : path_(std::move(path)) {
  temp_ = path_;
  temp_ += ".tmp";
}

StagedFile::~StagedFile() {
  if (committed_) return;
  std::error_code ignored;
  std::filesystem::remove(temp_, ignored);
}

// POSIX calls rather than a stream: a stream reports a failed write as a bit, without errno, and a full
// disk must be told apart from a bug.
void StagedFile::write_text(const std::string& content) const {
  const int fd = ::open(temp_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw OutputError(path_, "cannot create " + temp_.filename().string(), errno);
  const char* data = content.data();
  std::size_t left = content.size();
  while (left > 0) {
    const ssize_t n = ::write(fd, data, left);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const int error = n < 0 ? errno : ENOSPC;
      ::close(fd);
      throw OutputError(path_, "cannot write", error);
    }
    data += n;
    left -= static_cast<std::size_t>(n);
  }
  if (::close(fd) != 0) throw OutputError(path_, "cannot write (close)", errno);
}

void StagedFile::commit() {
  if (::rename(temp_.c_str(), path_.c_str()) != 0)
    throw OutputError(path_, "cannot rename " + temp_.filename().string() + " into place", errno);
  committed_ = true;
}

void write_atomically(const std::filesystem::path& path,
                      const std::function<void(const std::filesystem::path& temp_path)>& write) {
  StagedFile file(path);
  write(file.temp_path());
  file.commit();
}

void write_text_atomically(const std::filesystem::path& path, const std::string& content) {
  StagedFile file(path);
  file.write_text(content);
  file.commit();
}

}  // namespace polydem
