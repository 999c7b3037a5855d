// haze bench all: the speed issue's whole benchmark in one run.
//
//   haze bench all [--scale S] [--search-scale S2] [--seconds T] [--python PY] [--skip-render]
//
// Runs, one after the other and with their own headings:
//   1. haze bench airlight: scalar and batched segment rates for the paper's Table 4 modes and
//      order 64, one and two threads, and the paper's fps beside haze's;
//   2. haze bench render --scale S --search-scale S2: the three paper scenes at S × 768² with
//      exact shadows against raymarch:N at matched image error (N searched at S2, confirmed at S);
//   3. tools/bench_mitsuba.py with the Python interpreter PY (default python3), where it can
//      `import mitsuba`; otherwise the part is skipped with a message saying how to enable it.
// Each part is this same executable (or the script) started as a child process, so a part
// that fails is reported and the others still run; the exit status is that of the first
// failing part.
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "command.hpp"

namespace {

namespace fs = std::filesystem;

struct Options {
  double scale = 1;
  double search_scale = 0.25;
  double seconds = 0.2;
  std::string python = "python3";
  bool skip_render = false;
};

// Single-quoted for /bin/sh.
std::string quoted(const std::string& s) {
  std::string out = "'";
  for (char c : s) {
    if (c == '\'')
      out += "'\\''";
    else
      out += c;
  }
  return out + "'";
}

int run_part(const std::string& title, const std::string& command) {
  std::printf("\n== %s\n$ %s\n", title.c_str(), command.c_str());
  std::fflush(stdout);
  const int status = std::system(command.c_str());
  if (status != 0) std::printf("(%s failed with status %d)\n", title.c_str(), status);
  return status == 0 ? 0 : haze::cli::exit_failure;
}

int run(const Options& o) {
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  const std::string haze = ec ? std::string("haze") : self.string();
  int result = 0;
  auto keep = [&](int status) {
    if (result == 0) result = status;
  };
  std::ostringstream seconds;
  seconds << o.seconds;
  keep(run_part("segment rates (haze bench airlight)",
                quoted(haze) + " bench airlight --threads 2 --seconds " + seconds.str()));
  if (!o.skip_render) {
    std::ostringstream cmd;
    cmd << quoted(haze) << " bench render --scale " << o.scale;
    if (o.search_scale > 0 && o.search_scale < o.scale) cmd << " --search-scale " << o.search_scale;
    keep(run_part("render times against ray marching (haze bench render)", cmd.str()));
  }
  // The Mitsuba comparison: the script beside the executable's source tree or in ./tools.
  fs::path script;
  for (const fs::path& candidate : {self.parent_path().parent_path() / "tools" / "bench_mitsuba.py",
                                    fs::path("tools") / "bench_mitsuba.py"})
    if (!candidate.empty() && fs::is_regular_file(candidate, ec)) {
      script = candidate;
      break;
    }
  std::printf("\n== Mitsuba 3 comparison (tools/bench_mitsuba.py)\n");
  if (script.empty()) {
    std::printf("skipped: tools/bench_mitsuba.py not found beside %s or in ./tools\n", haze.c_str());
  } else if (std::system((quoted(o.python) + " -c 'import mitsuba' >/dev/null 2>&1").c_str()) != 0) {
    std::printf("skipped: %s cannot import mitsuba (python3 -m venv mts && mts/bin/pip install "
                "mitsuba numpy, then --python mts/bin/python)\n",
                o.python.c_str());
  } else {
    keep(run_part("Mitsuba 3 volpath against haze",
                  quoted(o.python) + " " + quoted(script.string()) + " --haze " + quoted(haze)));
  }
  std::fflush(stdout);
  return result;
}

haze::cli::NestedRegistration reg{
    "bench", "all",
    "The whole speed benchmark in one run: segment rates and fps against the paper, render times "
    "against ray marching, and Mitsuba 3 where it is importable",
    [](CLI::App& sub) -> haze::cli::CommandBody {
      auto o = std::make_shared<Options>();
      sub.add_option("--scale", o->scale, "fraction of the paper scenes' 768x768 for the render part (default 1)")
          ->check(CLI::Range(0.01, 4.0));
      sub.add_option("--search-scale", o->search_scale,
                     "scale at which raymarch's step count is searched before it is confirmed at --scale (default 0.25)")
          ->check(CLI::Range(0.01, 4.0));
      sub.add_option("--seconds", o->seconds, "time per segment-rate measurement (default 0.2)")
          ->check(CLI::PositiveNumber);
      sub.add_option("--python", o->python, "Python interpreter for the Mitsuba part (default python3)");
      sub.add_flag("--skip-render", o->skip_render, "leave out the render part (minutes at full size)");
      return [o] { return run(*o); };
    }};

}  // namespace
