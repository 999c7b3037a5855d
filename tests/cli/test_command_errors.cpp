// `haze compare`, `haze study` and `haze bench` on bad input, as a user runs them: the exact
// exit code (command.hpp: exit_failure 1 for a bad input file or a failed write, exit_usage 2
// for a bad command line) and a stderr that names the file and what was expected. Every run
// is short: the images are 4×2 renders, the study table is two lines written here.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace {

namespace fs = std::filesystem;

fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / (name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

struct RunResult {
  int status;
  std::string out, err;
};

// Runs `haze ARGS` in directory `dir`, stdout and stderr apart.
RunResult run(const fs::path& dir, const std::string& args) {
  const fs::path out = dir / "stdout.txt", err = dir / "stderr.txt";
  const std::string cmd = "cd " + dir.string() + " && " + HAZE_BINARY + " " + args + " >" + out.string() +
                          " 2>" + err.string();
  const int status = std::system(cmd.c_str());
  auto slurp = [](const fs::path& p) {
    std::ifstream in(p);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
  };
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, slurp(out), slurp(err)};
}

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

// A tiny unoccluded scene of w × h pixels.
void write_scene(const fs::path& file, int w, int h) {
  std::ofstream(file) << "[camera]\nresolution = [" << w << ", " << h
                      << "]\n[[light]]\nposition = [0, 1, 0]\nintensity = 5\n";
}

TEST(CompareErrors, MissingUnreadableMismatchedAndUnwritable) {
  const fs::path d = fresh_dir("haze_test_compare_errors");
  write_scene(d / "a.toml", 4, 2);
  write_scene(d / "b.toml", 4, 3);
  ASSERT_EQ(run(d, "render a.toml -q -o a.exr").status, 0);
  ASSERT_EQ(run(d, "render b.toml -q -o b.exr").status, 0);
  std::ofstream(d / "junk.exr") << "not an image\n";

  RunResult r = run(d, "compare a.exr a.exr");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.err, "");

  // A file that is not there: a usage error from the command line checks, naming the file.
  r = run(d, "compare missing.exr a.exr");
  EXPECT_EQ(r.status, 2);
  EXPECT_TRUE(contains(r.err, "A: File does not exist: missing.exr")) << r.err;
  r = run(d, "compare a.exr");
  EXPECT_EQ(r.status, 2);
  EXPECT_TRUE(contains(r.err, "B is required")) << r.err;

  // A file that is there but no image, and images of different sizes: the work fails.
  r = run(d, "compare junk.exr a.exr");
  EXPECT_EQ(r.status, 1);
  EXPECT_EQ(r.err.rfind("haze compare: error: cannot read junk.exr: ", 0), 0u) << r.err;
  EXPECT_TRUE(contains(r.err, "not an OpenEXR file")) << r.err;
  EXPECT_EQ(r.out, "");
  r = run(d, "compare a.exr b.exr");
  EXPECT_EQ(r.status, 1);
  EXPECT_EQ(r.err, "haze compare: error: the images differ in size: 4x2 and 4x3\n");

  // A bad option value, and an error image that cannot be written.
  r = run(d, "compare a.exr a.exr --range 0");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err.rfind("--range: Value 0 not in range", 0), 0u) << r.err;
  r = run(d, "compare a.exr a.exr -o no_such_dir/e.png");
  EXPECT_EQ(r.status, 1);
  EXPECT_EQ(r.err.rfind("haze compare: error: cannot write no_such_dir/e.png: ", 0), 0u) << r.err;
  fs::remove_all(d);
}

// One row of a reference table in the format of tests/airlight/reference/segments.jsonl.
const char* good_row =
    R"({"eye": [0, 0, 0], "dir": [1, 0, 0], "t0": 0.0, "t1": 5.0, "light": {"position": [2, 1, 0], )"
    R"("intensity": 1.0}, "medium": {"sigma_s": 0.1, "sigma_a": 0.0}, "id": "a", "L_ref": 0.01, "B": 0.02})";

TEST(StudyErrors, MissingOrMalformedTableAndBadMethodsOrOptions) {
  const fs::path d = fresh_dir("haze_test_study_errors");
  auto table = [&](const std::string& name, const std::string& second_line) {
    std::ofstream(d / name) << good_row << "\n" << second_line << "\n";
    return name;
  };
  std::ofstream(d / "good.jsonl") << good_row << "\n";
  RunResult r = run(d, "study --table good.jsonl --methods closed-form --min-ns 1");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(contains(r.out, "haze study: 1 segments, 1 method settings")) << r.out;

  // The table: missing, a line that is not JSON, a vector of two numbers, a missing field.
  r = run(d, "study --table missing.jsonl --methods closed-form");
  EXPECT_EQ(r.status, 1);
  EXPECT_EQ(r.err, "haze study: missing.jsonl: cannot open the reference table (run from the repository "
                   "root or pass --table)\n");
  r = run(d, "study --methods closed-form --table " + table("cut.jsonl", R"({"eye": [0, 0, 0], "dir": )"));
  EXPECT_EQ(r.status, 1);
  EXPECT_EQ(r.err.rfind("haze study: cut.jsonl:2: ", 0), 0u) << r.err;
  EXPECT_TRUE(contains(r.err, "unexpected end of input; expected '[', '{', or a literal")) << r.err;
  r = run(d, "study --methods closed-form --table " +
                 table("short.jsonl", R"({"eye": [0, 0], "dir": [1, 0, 0], "light": {"position": [2, 1, 0]}})"));
  EXPECT_EQ(r.status, 1);
  EXPECT_EQ(r.err, "haze study: short.jsonl:2: eye: expected [x, y, z] (three numbers), got [0,0]\n");
  r = run(d, "study --methods closed-form --table " +
                 table("no_b.jsonl", R"({"eye": [0, 0, 0], "dir": [1, 0, 0], "light": {"position": [2, 1, 0]}, )"
                                     R"("medium": {"sigma_s": 0.1}, "L_ref": 1})"));
  EXPECT_EQ(r.status, 1);
  EXPECT_EQ(r.err.rfind("haze study: no_b.jsonl:2: ", 0), 0u) << r.err;
  EXPECT_TRUE(contains(r.err, "key 'B' not found")) << r.err;

  // Methods are checked before the run: unknown names and bad counts are usage errors.
  r = run(d, "study --table good.jsonl --methods closed-form,nope");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err.rfind("haze study: --methods: unknown method 'nope' (expected one of: closed-form, closed-form:TOL, paper, "
                        "gauss:N, ",
                        0),
            0u)
      << r.err;
  EXPECT_EQ(r.out, "");
  r = run(d, "study --table good.jsonl --methods gauss:0");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err, "haze study: --methods: method 'gauss:0': the count after ':' must be an integer in "
                   "1..4096, got '0'\n");

  // Bad option values, and a CSV that cannot be written.
  r = run(d, "study --table good.jsonl --subsample 0");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err.rfind("--subsample: Value 0 not in range", 0), 0u) << r.err;
  r = run(d, "study --table good.jsonl --min-ns x");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err.rfind("--min-ns: ", 0), 0u) << r.err;
  r = run(d, "study --table good.jsonl --methods closed-form --csv no_such_dir/s.csv");
  EXPECT_EQ(r.status, 1);
  EXPECT_EQ(r.err, "haze study: no_such_dir/s.csv: cannot write the CSV\n");
  fs::remove_all(d);
}

TEST(BenchErrors, MissingOrMalformedScenesBadOptionsAndUnwritableCsv) {
  const fs::path d = fresh_dir("haze_test_bench_errors");
  std::ofstream(d / "bad.toml") << "[camera]\nresolution = [4, 2]\nfov = 3\n";

  // Scene files: reported by haze's top-level handler, with the file (and line, column).
  for (const char* sub : {"render", "rays"}) {
    RunResult r = run(d, std::string("bench ") + sub + " missing.toml");
    EXPECT_EQ(r.status, 1) << sub;
    EXPECT_EQ(r.err, "haze: error: missing.toml: error: cannot open the scene file\n") << sub;
    r = run(d, std::string("bench ") + sub + " bad.toml");
    EXPECT_EQ(r.status, 1) << sub;
    EXPECT_EQ(r.err, "haze: error: bad.toml:3:1: error: unknown key 'fov' in [camera]; expected one of: "
                     "position, look_at, up, vfov, resolution\nfov = 3\n^\n")
        << sub;
  }

  // Bad option values and a missing subcommand: usage errors before any measurement.
  RunResult r = run(d, "bench render --scale 9");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err.rfind("--scale: Value 9 not in range 0.010000 to 4.000000\n", 0), 0u) << r.err;
  r = run(d, "bench airlight --threads 0");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err.rfind("--threads: Value 0 not in range 1 to 256\n", 0), 0u) << r.err;
  r = run(d, "bench order --seconds 0");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err.rfind("--seconds: Value 0 not in range", 0), 0u) << r.err;
  r = run(d, "bench");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err.rfind("A subcommand is required\n", 0), 0u) << r.err;
  EXPECT_EQ(r.out, "");

  // A CSV that cannot be written fails before the measurements.
  r = run(d, "bench order --seconds 0.001 --csv no_such_dir/o.csv");
  EXPECT_EQ(r.status, 1);
  EXPECT_EQ(r.err, "haze bench order: no_such_dir/o.csv: cannot write the CSV\n");
  EXPECT_EQ(r.out, "");
  fs::remove_all(d);
}

}  // namespace

namespace {

// haze render refuses a scene that would render black for want of content, writing nothing.
TEST(RenderErrors, EmptyLightlessAndNotTomlScenesAreRefused) {
  const fs::path d = fresh_dir("haze_test_render_empty");
  std::ofstream(d / "e.json") << "";
  std::ofstream(d / "dark.toml") << "[camera]\nresolution = [4, 2]\n";
  std::ofstream(d / "j.json") << "{\"camera\": {}}\n";
  RunResult r = run(d, "render e.json -q -o e.exr");
  EXPECT_EQ(r.status, 1);
  EXPECT_TRUE(contains(r.err, "e.json:1:1: error: the scene file is empty; expected a TOML scene with at least one "
                              "[[light]] (e.json is not named .toml; haze reads TOML scene files)"))
      << r.err;
  r = run(d, "render dark.toml -q -o dark.exr");
  EXPECT_EQ(r.status, 1);
  EXPECT_TRUE(contains(r.err, "dark.toml:3:1: error: the scene has no [[light]]")) << r.err;
  r = run(d, "render j.json -q -o j.exr");
  EXPECT_EQ(r.status, 1);
  EXPECT_TRUE(contains(r.err, "j.json:1:1: error: not a TOML file (invalid TOML:")) << r.err;
  for (const char* f : {"e.exr", "dark.exr", "j.exr"}) EXPECT_FALSE(fs::exists(d / f)) << f;
  fs::remove_all(d);
}

}  // namespace
