// The real polydem-solve binary in a child process, for tests that stop, kill and resume it: start it
// with its stderr in a file, wait for it, read what its run directory holds.
#pragma once

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

namespace polydem::test {

inline std::string read_text(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

inline void write_bytes(const std::filesystem::path& file, const std::string& bytes) {
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  out << bytes;
}

// The files a collection (run.pvd, particles.pvd, walls.pvd) lists, in order.
inline std::vector<std::string> frames_listed(const std::filesystem::path& pvd) {
  const std::string text = read_text(pvd);
  std::vector<std::string> names;
  const std::regex file(R"(file="([^"]+)\")");
  for (auto it = std::sregex_iterator(text.begin(), text.end(), file); it != std::sregex_iterator(); ++it)
    names.push_back((*it)[1].str());
  return names;
}

class SolveProcess {
 public:
  SolveProcess() = default;
  SolveProcess(const SolveProcess&) = delete;
  SolveProcess& operator=(const SolveProcess&) = delete;
  ~SolveProcess() {
    if (pid_ > 0) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
  }

  // Starts argv[0] with these arguments; stdout to out_file, stderr to err_file.
  void start(const std::vector<std::string>& arguments, const std::filesystem::path& out_file,
             const std::filesystem::path& err_file) {
    err_file_ = err_file;
    // The child's freopen would flush what the test printed but stdio still buffers, a second time.
    std::fflush(stdout), std::fflush(stderr);
    pid_ = ::fork();
    if (pid_ == 0) {
      if (!std::freopen(out_file.c_str(), "w", stdout) || !std::freopen(err_file.c_str(), "w", stderr))
        _exit(127);
      std::vector<char*> argv;
      for (const std::string& a : arguments) argv.push_back(const_cast<char*>(a.c_str()));
      argv.push_back(nullptr);
      ::execv(argv[0], argv.data());
      _exit(127);
    }
  }
  bool running() {
    int status = 0;
    if (pid_ <= 0 || ::waitpid(pid_, &status, WNOHANG) == 0) return pid_ > 0;
    status_ = status;
    pid_ = -1;
    return false;
  }
  // The raw wait status, after sending `signal` (0: none, just wait).
  int stop(int signal = 0) {
    if (pid_ <= 0) return status_;
    if (signal != 0) ::kill(pid_, signal);
    ::waitpid(pid_, &status_, 0);
    pid_ = -1;
    return status_;
  }
  // The exit code, or 128 + the signal that killed it.
  int wait_exit_code() {
    const int status = stop();
    return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  }
  std::string errors() const { return read_text(err_file_); }
  pid_t pid() const { return pid_; }

 private:
  pid_t pid_ = -1;
  int status_ = 0;
  std::filesystem::path err_file_;
};

// Waits until the run in `dir` has written checkpoint.bin and run.json lists at least `frames` frames;
// false when the process ended without them or two minutes passed. A run that wrote them and then ended
// still counts: once the process is seen to have ended, the files are looked at once more, since it may
// have written them between the last look and its end.
inline bool wait_for_checkpoint(SolveProcess& p, const std::filesystem::path& dir, int frames) {
  const auto written = [&] {
    const std::string text = read_text(dir / "run.json");
    return !text.empty() && std::filesystem::exists(dir / "checkpoint.bin") &&
           nlohmann::json::parse(text).at("frames").get<int>() >= frames;
  };
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (std::chrono::steady_clock::now() < deadline) {
    if (written()) return true;
    if (!p.running()) return written();
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return false;
}

// The command prefix that runs a program under strace, killed by SIGKILL at its k-th rename(2) exactly.
inline std::vector<std::string> killed_at_rename(int k) {
  return {"/usr/bin/env", "strace",
          "-f",           "-qq",
          "-o",           "/dev/null",
          "-e",           "trace=rename",
          "-e",           "inject=rename:signal=SIGKILL:when=" + std::to_string(k)};
}

// The stop-and-continue tests' run: a dozen spheres falling out of design 1 to 0.4 s, frames every 160
// steps, a checkpoint every 256 steps (the wall-clock interval is tiny, so the run checks it at every
// 256th step); `extra` is one more --set.
inline std::vector<std::string> small_checkpointed_run(const std::filesystem::path& out, int threads,
                                                       const std::string& extra = "") {
  std::vector<std::string> a = {POLYDEM_SOLVE_BIN,
                                std::string(POLYDEM_SOURCE_DIR) + "/hoppers/design1.cfg",
                                "--set",
                                "fill.mass=0.1",
                                "--set",
                                "stop.enabled=false",
                                "--set",
                                "output.checkpoint_interval=1e-6",
                                "--end-time",
                                "0.4",
                                "--frame-interval",
                                "0.002",
                                "--threads",
                                std::to_string(threads),
                                "--out",
                                out.string()};
  if (!extra.empty()) a.insert(a.begin() + 2, {"--set", extra});
  return a;
}

// Runs to the end; returns the exit code (stderr in err_file).
inline int run_solve(const std::vector<std::string>& arguments, const std::filesystem::path& err_file) {
  SolveProcess p;
  p.start(arguments, "/dev/null", err_file);
  return p.wait_exit_code();
}

}  // namespace polydem::test
