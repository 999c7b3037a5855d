// haze airlight as a user runs it: one output line per input line, errors by line number with
// the exact text, the rest of the input still processed, and an analytic special case.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace {

struct Output {
  int status;
  std::vector<std::string> lines;
};

Output run_airlight(const std::string& input) {
  // One file per test process: ctest runs the tests of this file in parallel.
  const std::string path = testing::TempDir() + "haze_airlight_input_" +
                           testing::UnitTest::GetInstance()->current_test_info()->name() + "_" +
                           std::to_string(getpid()) + ".jsonl";
  std::ofstream(path) << input;
  const std::string cmd = std::string(HAZE_BINARY) + " airlight < " + path;
  FILE* p = popen(cmd.c_str(), "r");
  std::string out;
  std::array<char, 4096> buf{};
  while (std::size_t n = std::fread(buf.data(), 1, buf.size(), p)) out.append(buf.data(), n);
  const int status = pclose(p);
  Output o{WIFEXITED(status) ? WEXITSTATUS(status) : -1, {}};
  std::istringstream ss(out);
  for (std::string l; std::getline(ss, l);) o.lines.push_back(l);
  return o;
}

const char* good =
    R"j({"eye":[0,0,0],"dir":[2,0,0],"t0":0,"t1":10,"light":{"position":[5,1,0]},"medium":{"sigma_s":0.1}})j";

TEST(AirlightCli, OneLinePerQueryAndErrorsByLine) {
  const Output o = run_airlight(std::string(good) + "\n" +
                                R"j({"eye":[0,0,0],"dir":[1,0,0],"light":{"position":[5,1,0]},"medium":{"sigma_s":0.1},"foo":1,"bar":2})j" "\n"
                                "{\"eye\":[0,0,\n" +
                                good + "\n");
  EXPECT_EQ(o.status, 1);
  ASSERT_EQ(o.lines.size(), 4u);
  EXPECT_EQ(o.lines[1],
            R"j({"error":"<stdin>:2: error: unknown keys 'bar', 'foo' in query (expected: eye, dir, t0, t1, light, medium, method, tol, id)"})j");
  EXPECT_EQ(o.lines[2].rfind(R"j({"error":"<stdin>:3:13: error: invalid JSON)j", 0), 0u) << o.lines[2];
  EXPECT_EQ(o.lines[0], o.lines[3]);  // later lines are unaffected by the bad ones
  EXPECT_EQ(o.lines[0].rfind(R"j({"L":)j", 0), 0u) << o.lines[0];
}

// "tol": a requested mixed error. graded, gk and closed-form take it (and meet it: the value is
// compared with the full-precision closed form, exact to ~1e-15 on this segment); a fixed-count
// method, a doubly given tolerance and an out-of-range one are refused with the sentence.
TEST(AirlightCli, RequestedTolerance) {
  const std::string base = R"j({"eye":[0,0,0],"dir":[2,0,0],"t0":0,"t1":10,"light":{"position":[5,1,0]},"medium":{"sigma_s":0.1,"sigma_a":0.3,"phase":"rayleigh"})j";
  const Output o = run_airlight(base + "}\n" + base + R"j(,"method":"graded","tol":1e-3})j" "\n" + base +
                                R"j(,"method":"gk","tol":1e-9})j" "\n" + base + R"j(,"tol":1e-6})j" "\n" + base +
                                R"j(,"method":"gauss:16","tol":1e-6})j" "\n" + base +
                                R"j(,"method":"gk:1e-3","tol":1e-6})j" "\n" + base + R"j(,"method":"gk","tol":0.5})j" "\n");
  EXPECT_EQ(o.status, 1);
  ASSERT_EQ(o.lines.size(), 7u);
  const auto ref = nlohmann::json::parse(o.lines[0]);
  const double L = ref["L"].get<double>(), B = ref["bound"].get<double>();
  for (int i : {1, 2, 3}) {
    const auto r = nlohmann::json::parse(o.lines[i]);
    const double tol = i == 1 ? 1e-3 : i == 2 ? 1e-9 : 1e-6;
    EXPECT_LE(std::abs(r["L"].get<double>() - L) / (std::abs(L) + 1e-3 * B), tol) << o.lines[i];
  }
  EXPECT_EQ(nlohmann::json::parse(o.lines[1])["method"], "graded:0.001");
  EXPECT_EQ(nlohmann::json::parse(o.lines[2])["method"], "gk:1e-09");
  EXPECT_EQ(nlohmann::json::parse(o.lines[3])["method"], "closed-form:1e-06");
  EXPECT_EQ(o.lines[4], R"j({"error":"<stdin>:5: error: tol: method 'gauss:16' takes no tolerance (its accuracy is what its count buys); closed-form, graded, gk and auto take one"})j");
  EXPECT_EQ(o.lines[5], R"j({"error":"<stdin>:6: error: tol: method 'gk:1e-3' names its tolerance already; give 'gk' with a tolerance, or the method alone"})j");
  EXPECT_EQ(o.lines[6], R"j({"error":"<stdin>:7: error: tol: tol must be a number in [1e-14, 0.1], got 0.5"})j");
}

TEST(AirlightCli, ValidationMessages) {
  const Output o = run_airlight(
      R"j({"eye":[0,0,0],"dir":[0,0,0],"light":{"position":[5,1,0]},"medium":{"sigma_s":0.1}})j" "\n"
      R"j({"eye":[0,0,0],"dir":[1,0,0],"light":{"position":[5,1,0],"distribution":{"spot":3}},"medium":{"sigma_s":0.1}})j" "\n"
      R"j({"eye":[0,0,0],"dir":[1,0,0],"t0":2,"t1":1,"light":{"position":[5,1,0]},"medium":{"sigma_s":0.1}})j" "\n"
      R"j({"eye":[0,0,0],"dir":[1,0,0],"light":{"position":[5,1,0]},"medium":{"sigma_s":0.1,"phase":{"hg":0.5,"order":4,"tol":1e-3}}})j" "\n"
      R"j({"eye":[0,0,0],"dir":[1,0,0],"light":{"position":[5,1,0]},"medium":{"sigma_s":0.1},"method":"magic"})j" "\n"
      R"j({"eye":[0,0],"dir":[1,0,0],"light":{"position":[5,1,0]},"medium":{"sigma_s":0.1}})j" "\n");
  ASSERT_EQ(o.lines.size(), 6u);
  EXPECT_EQ(o.lines[0], R"j({"error":"<stdin>:1: error: dir: must not be the zero vector"})j");
  EXPECT_EQ(o.lines[1],
            R"j({"error":"<stdin>:2: error: light.distribution.spot: expected an even exponent (ς^n with n odd is negative behind the light; add \"cutoff\": 0 for a one-sided spot), got 3"})j");
  EXPECT_EQ(o.lines[2], R"j({"error":"<stdin>:3: error: t1: must be ≥ t0 (or \"inf\")"})j");
  EXPECT_EQ(o.lines[3],
            R"j({"error":"<stdin>:4: error: medium.phase: expected either order or tol with hg, not both"})j");
  EXPECT_EQ(o.lines[4].rfind(R"j({"error":"<stdin>:5: error: method: unknown method 'magic' (expected one of: )j", 0), 0u)
      << o.lines[4];
  EXPECT_EQ(o.lines[5], R"j({"error":"<stdin>:6: error: eye: expected an array of 3 numbers, got [0,0]"})j");
}

// Phase functions and distributions are read by the scenes' grammar (haze::input): the same
// forms and messages, examples spelt in JSON.
TEST(AirlightCli, SharedGrammarMessages) {
  const std::string q = R"j({"eye":[0,0,0],"dir":[1,0,0],"light":{"position":[5,1,0])j";
  const Output o = run_airlight(
      q + R"j(},"medium":{"sigma_s":0.1,"phase":"fog"}})j" "\n" +
      q + R"j(,"distribution":{"legendre":[1],"order":3}},"medium":{"sigma_s":0.1}})j" "\n" +
      q + R"j(,"distribution":{"pieces":[{"from":0,"legendre":[1]}]}},"medium":{"sigma_s":0.1}})j" "\n" +
      q + R"j(},"medium":{"sigma_s":0.1,"phase":{"hg":0.5}}})j" "\n");
  ASSERT_EQ(o.lines.size(), 4u);
  EXPECT_EQ(o.lines[0],
            R"j({"error":"<stdin>:1: error: medium.phase: unknown phase function \"fog\"; expected \"isotropic\", \"rayleigh\", \"hazy-mie\", \"murky-mie\", {\"legendre\": [...]}, {\"power\": [...]}, {\"hg\": g, \"order\": N}, {\"hg\": g, \"tol\": t}, {\"pieces\": [...]} or {\"file\": \"fit.json\"}"})j");
  EXPECT_EQ(o.lines[1],
            R"j({"error":"<stdin>:2: error: light.distribution: unknown key 'order' in a distribution table; expected one of: spot, cutoff, legendre, power, pieces, file"})j");
  EXPECT_EQ(o.lines[2],
            R"j({"error":"<stdin>:3: error: light.distribution.pieces[0]: expected a piece {\"from\": c0, \"to\": c1, \"legendre\": [...]} or {\"from\": c0, \"to\": c1, \"power\": [...]}, without to"})j");
  EXPECT_EQ(o.lines[3].rfind(R"j({"L":)j", 0), 0u) << o.lines[3];  // hg alone: tol 1e-4, as in a scene
}

// E_2(x) = e^{-x} - x E_1(x), with E_1(x) = -Ei(-x).
double expint_e2(double x) { return std::exp(-x) + x * std::expint(-x); }

TEST(AirlightCli, LightOnTheRayBehindTheEyeIsAnalytic) {
  // Ray pointing away from a light a distance D behind the eye, on the ray's line:
  // d = t + D, so L = σs I/(4π) ∫_0^∞ e^{-σt (2t + D)}/(t + D)² dt = σs I/(4π) e^{σt D} E_2(2σt D)/D.
  const double D = 2.0, sigma_s = 0.3, sigma_a = 0.1, I = 5.0, st = sigma_s + sigma_a;
  const Output o = run_airlight(
      R"j({"eye":[1,1,1],"dir":[0,0,1],"light":{"position":[1,1,-1],"intensity":5},"medium":{"sigma_s":0.3,"sigma_a":0.1}})j");
  ASSERT_EQ(o.lines.size(), 1u);
  const auto j = nlohmann::json::parse(o.lines[0]);
  const double expected = sigma_s * I / (4 * M_PI) * std::exp(st * D) * expint_e2(2 * st * D) / D;
  EXPECT_NEAR(j["L"].get<double>(), expected, 1e-13 * expected) << o.lines[0];
  EXPECT_EQ(j["terms"].get<int>(), 0);
}

}  // namespace

namespace {

// Piecewise (compact) lights and phases, end to end through haze airlight, against the mpmath
// table in airlight/piecewise_reference (breakpoints before, at and after the closest approach,
// tangent and nearly tangent rays, a ray that never enters the cone, the eye inside a cone).
TEST(AirlightCli, PiecewiseDistributionsMatchReference) {
  std::ifstream in(std::string(HAZE_TEST_DATA_DIR) + "/airlight/piecewise_reference/piecewise.jsonl");
  std::vector<nlohmann::json> refs;
  std::string input;
  for (std::string line; std::getline(in, line);) {
    if (line.empty()) continue;
    auto q = nlohmann::json::parse(line);
    refs.push_back(q);
    for (const char* k : {"L_ref", "L_ref_str", "B"}) q.erase(k);
    input += q.dump() + "\n";
  }
  ASSERT_GE(refs.size(), 20u);
  const Output o = run_airlight(input);
  EXPECT_EQ(o.status, 0);
  ASSERT_EQ(o.lines.size(), refs.size());
  for (std::size_t i = 0; i < refs.size(); ++i) {
    const auto r = nlohmann::json::parse(o.lines[i]);
    ASSERT_TRUE(r.contains("L")) << o.lines[i];
    const double L = r["L"].get<double>(), ref = refs[i]["L_ref"].get<double>();
    const double B = refs[i]["B"].get<double>();
    const double err = std::abs(L - ref) / (std::abs(ref) + 1e-3 * B);
    // A ray dipping 1e-8 (relative) into a cone is ill-conditioned in its input: the width of
    // the lit arc goes as sqrt(ρ² - c²), and ρ (from the ray and axis, rounded to doubles) is
    // only known to ~1e-16 absolute: ρ² - c² = 2e-8 ρ² carries a relative error ~5e-9, and so
    // does the value (measured 6e-9 relative, mixed error 4e-11).
    const bool ill_conditioned = refs[i]["id"].get<std::string>().find("1e-08") != std::string::npos;
    EXPECT_LE(err, ill_conditioned ? 1e-10 : 1e-12) << refs[i]["id"] << ": L " << L << " ref " << ref;
    EXPECT_GE(L, -1e-12 * B) << refs[i]["id"];
    std::printf("  %-40s mixed error %.2e\n", refs[i]["id"].get<std::string>().c_str(), err);
  }
}

// The study's methods are selectable per query; sun2005 refuses what it does not model with
// the method's own sentence, and the other lines go on.
TEST(AirlightCli, StudyMethodsBySelection) {
  const std::string q =
      R"j({"eye":[0,0,0],"dir":[1,0,0],"t0":0,"t1":10,"light":{"position":[5,1,0]},"medium":{"sigma_s":0.1)j";
  const Output o = run_airlight(q + R"j(},"method":"sun2005"})j" "\n" +
                                q + R"j(,"phase":"rayleigh"},"method":"sun2005"})j" "\n" +
                                q + R"j(,"phase":"rayleigh"},"method":"taylor:6"})j" "\n" +
                                q + R"j(,"phase":"rayleigh"}})j" "\n" + q + R"j(}})j" "\n");
  EXPECT_EQ(o.status, 1);
  ASSERT_EQ(o.lines.size(), 5u);
  EXPECT_EQ(o.lines[1],
            R"j({"error":"<stdin>:2: error: sun2005 (Sun et al. 2005) models an isotropic phase function and an isotropic light only (got phase order 2, light order 0)"})j");
  const auto sun = nlohmann::json::parse(o.lines[0]), taylor = nlohmann::json::parse(o.lines[2]);
  const auto cf_rayleigh = nlohmann::json::parse(o.lines[3]), cf_iso = nlohmann::json::parse(o.lines[4]);
  EXPECT_EQ(sun["method"], "sun2005");
  EXPECT_EQ(taylor["method"], "taylor:6");
  // Both approximate the closed form: the table to its interpolation error, the Taylor form to
  // its truncation (a few per cent for Rayleigh).
  EXPECT_NEAR(sun["L"].get<double>(), cf_iso["L"].get<double>(), 1e-3 * cf_iso["L"].get<double>());
  EXPECT_NE(sun["L"].get<double>(), cf_iso["L"].get<double>());
  EXPECT_NEAR(taylor["L"].get<double>(), cf_rayleigh["L"].get<double>(), 0.1 * cf_rayleigh["L"].get<double>());
}

}  // namespace
