// haze fit end to end: the distribution file, the plot, the one-line summary and exit codes.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>

#include "haze/fit/distribution_file.hpp"

namespace {

const std::string data_dir = std::string(HAZE_TEST_DATA_DIR) + "/fit/data/";

struct RunResult {
  int status;
  std::string out;  // stdout
  std::string err;  // stderr
};

std::string temp_dir() {
  static std::string dir = [] {
    std::string t = ::testing::TempDir() + "haze_fit_cli_XXXXXX";
    return std::string(mkdtemp(t.data()));
  }();
  return dir;
}

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

RunResult run(const std::string& args) {
  const std::string err_file = temp_dir() + "/stderr.txt";
  const std::string cmd = std::string(HAZE_BINARY) + " fit " + args + " 2>" + err_file;
  FILE* p = popen(cmd.c_str(), "r");
  std::string out;
  std::array<char, 4096> buf{};
  while (std::size_t n = std::fread(buf.data(), 1, buf.size(), p)) out.append(buf.data(), n);
  const int status = pclose(p);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out, slurp(err_file)};
}

TEST(FitCli, WritesDistributionPlotAndOneLineSummary) {
  const std::string out = temp_dir() + "/rot.json", png = temp_dir() + "/rot.png";
  const RunResult r = run(data_dir + "profile_rotational.csv -o " + out + " --order 6 --plot " + png);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << r.out;
  EXPECT_NE(r.out.find("order 6"), std::string::npos) << r.out;
  const haze::fit::DistributionFile d = haze::fit::read_distribution_file(out);
  EXPECT_FALSE(d.phase);
  const double b[] = {1.0, 1.2, 0.9, 0.55, 0.25, 0.08, 0.02};
  ASSERT_EQ(d.legendre.size(), 7u);
  for (int n = 0; n < 7; ++n) EXPECT_NEAR(d.legendre[n], b[n], 1e-9);
  EXPECT_NEAR(d.candela, 500.0, 1e-6);
  EXPECT_NEAR(d.watt_per_sr, 500.0 / 683.0, 1e-9);
  // The same D through airlight's CosinePolynomial, and the flux 4π·I·b_0 it implies.
  const haze::airlight::CosinePolynomial D = haze::fit::to_cosine_polynomial(d);
  EXPECT_NEAR(D(1.0), 1.0 + 1.2 + 0.9 + 0.55 + 0.25 + 0.08 + 0.02, 1e-9);
  EXPECT_NEAR(D.sphere_integral() * d.candela, 4 * 3.14159265358979323846 * 500.0, 1e-6);
  const std::string text = slurp(out);
  for (const char* key : {"\"source\"", "\"luminous_efficacy_lm_per_w\": 683.0", "\"rms_error\"", "\"max_error\"",
                          "\"flux_error\"", "\"min_over_peak\"", "profile_rotational.csv"})
    EXPECT_NE(text.find(key), std::string::npos) << key;
  const std::string image = slurp(png);
  ASSERT_GT(image.size(), 8u);
  EXPECT_EQ(image.substr(1, 3), "PNG");
}

TEST(FitCli, AsymmetricProfileWarns) {
  const RunResult r = run(data_dir + "roadway_TypeII_AEL_ASA15M_bilateral.ies -o " + temp_dir() + "/road.json");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("is not rotationally symmetric"), std::string::npos) << r.err;
}

TEST(FitCli, PhaseTable) {
  const std::string table = temp_dir() + "/iso.csv";
  {
    std::ofstream t(table);
    t << "mu,p\n-1,0.1\n0,0.1\n1,0.1\n";
  }
  const RunResult r = run("--phase " + table + " -o " + temp_dir() + "/iso.json");
  ASSERT_EQ(r.status, 0) << r.err;
  const haze::fit::DistributionFile d = haze::fit::read_distribution_file(temp_dir() + "/iso.json");
  EXPECT_TRUE(d.phase);
  ASSERT_EQ(d.legendre.size(), 1u);  // isotropic: a_0 = 1 only
  EXPECT_EQ(d.legendre[0], 1.0);
}

TEST(FitCli, MalformedProfileExitsOneWithPosition) {
  const std::string bad = temp_dir() + "/bad.ies";
  {
    std::ofstream t(bad);
    t << "IESNA:LM-63-2002\nTILT=NONE\n1 -1 1 3 1 1 1 0 0 0\n1 1 10\n0 45 90\n0\n1 2 oops\n";
  }
  const RunResult r = run(bad + " -o " + temp_dir() + "/bad.json");
  EXPECT_EQ(r.status, 1);
  EXPECT_EQ(r.err, "haze fit: error: " + bad + ":7:5: error: expected candela value (number >= 0) got 'oops'\n"
                   "1 2 oops\n"
                   "    ^\n");
  EXPECT_TRUE(slurp(temp_dir() + "/bad.json").empty());  // nothing written
}

TEST(FitCli, UsageErrorsExitTwo) {
  EXPECT_EQ(run(data_dir + "profile_rotational.csv").status, 2);  // no -o
  EXPECT_EQ(run(data_dir + "profile_rotational.csv -o x.json --tol -1").status, 2);
  EXPECT_EQ(run(data_dir + "profile_rotational.csv -o x.json --no-such-flag").status, 2);
}

TEST(FitCli, ForcedOrderAboveTheDataIsAnError) {
  const RunResult r = run(data_dir + "profile_rotational.csv -o " + temp_dir() + "/x.json --order 100");
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("--order 100 needs more than the profile's 73 angles"), std::string::npos) << r.err;
}

}  // namespace
