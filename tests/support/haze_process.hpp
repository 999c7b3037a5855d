#pragma once
// What the tests that run the `haze` binary share: a fresh scratch directory per process, and
// running `haze ARGS` with its output captured (HAZE_BINARY is set by tests/CMakeLists.txt).
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <string>

namespace haze::test {

// A fresh, empty directory of this process under the system's temporary directory (other test
// processes may use the same names at the same time: the process id tells them apart).
inline std::filesystem::path fresh_dir(const std::string& name) {
  const std::filesystem::path d = std::filesystem::temp_directory_path() / (name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

struct RunResult {
  int status;       // exit code, or -1 when the process did not exit normally
  std::string out;  // standard output and standard error, interleaved
};

// Runs `haze ARGS` through the shell (ARGS may redirect), stdout and stderr together.
inline RunResult run_haze(const std::string& args) {
  const std::string cmd = std::string(HAZE_BINARY) + " " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  RunResult r{-1, {}};
  if (p == nullptr) return r;
  std::array<char, 4096> buf{};
  while (std::size_t n = std::fread(buf.data(), 1, buf.size(), p)) r.out.append(buf.data(), n);
  const int status = pclose(p);
  r.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

}  // namespace haze::test
