// write_text_file, the writer of every text output of polydem-post: a file is there whole or not at all.
// A full disk is made with RLIMIT_FSIZE in a child process, so the limit touches nothing else.
#include <gtest/gtest.h>

#include <csignal>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include "polydem_post/errors.hpp"
#include "polydem_post/text_file.hpp"
#include "synthetic_run.hpp"

namespace polydem {
namespace {

namespace fs = std::filesystem;

std::string slurp(const fs::path& file) {
  std::ostringstream text;
  text << std::ifstream(file, std::ios::binary).rdbuf();
  return text.str();
}

TEST(TextFile, WritesTheWholeTextAndLeavesNoTemporaryFile) {
  ScratchDir scratch;
  const fs::path file = scratch.path() / "table.md";
  write_text_file(file, "first\n");
  write_text_file(file, "| a | b |\n|---|---|\n");  // over an earlier file
  EXPECT_EQ(slurp(file), "| a | b |\n|---|---|\n");
  EXPECT_FALSE(fs::exists(scratch.path() / "table.md.tmp"));
}

TEST(TextFile, AnUnwritablePlaceIsARequestErrorNamingTheFile) {
  ScratchDir scratch;
  const fs::path file = scratch.path() / "no-such-dir" / "out.csv";
  try {
    write_text_file(file, "x\n");
    FAIL() << "no error";
  } catch (const RequestError& error) {
    EXPECT_NE(std::string(error.what()).find(file.string() + ": cannot be written"), std::string::npos)
        << error.what();
  }
  EXPECT_FALSE(fs::exists(scratch.path() / "no-such-dir"));
}

// The disk fills up half-way through: the earlier file stays as it was and no partial file is left.
TEST(TextFile, AFullDiskKeepsTheEarlierFileAndLeavesNoPartOfTheNewOne) {
  ScratchDir scratch;
  const fs::path file = scratch.path() / "mass.csv";
  write_text_file(file, "earlier\n");
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    std::signal(SIGXFSZ, SIG_IGN);  // a write past the limit then fails with EFBIG instead of killing
    const rlimit limit{4096, 4096};
    if (::setrlimit(RLIMIT_FSIZE, &limit) != 0) ::_exit(3);
    try {
      write_text_file(file, std::string(1 << 20, 'x'));
    } catch (const RequestError&) {
      ::_exit(0);
    }
    ::_exit(1);  // no error: the limit did not bite
  }
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0) << "1: the write did not fail; 3: setrlimit failed";
  EXPECT_EQ(slurp(file), "earlier\n");
  EXPECT_FALSE(fs::exists(scratch.path() / "mass.csv.tmp"));
}

}  // namespace
}  // namespace polydem
