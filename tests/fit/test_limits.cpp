// Input limits of the fit readers: file size (max_input_file_bytes), devices, and the order of a
// distribution file (max_distribution_order), each a ParseError with file, line and column.
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "haze/fit/distribution_file.hpp"
#include "haze/fit/parse_error.hpp"
#include "haze/fit/profile.hpp"

namespace {

namespace fs = std::filesystem;
using haze::fit::ParseError;

template <class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const ParseError& e) {
    return e.what();
  }
  return "";
}

TEST(FitLimits, FileSize) {
  const fs::path f = fs::path(testing::TempDir()) / ("haze_big_" + std::to_string(getpid()) + ".ies");
  std::ofstream(f) << "";
  fs::resize_file(f, haze::fit::max_input_file_bytes + 1);  // sparse: quick
  EXPECT_EQ(error_of([&] { haze::fit::read_profile(f.string()); }),
            f.string() + ": error: expected a file of at most 67108864 bytes (64 MiB) got 67108865 bytes");
  fs::remove(f);
  EXPECT_EQ(error_of([&] { haze::fit::read_file_bytes("/dev/zero"); }),
            "/dev/zero: error: expected a regular file got '/dev/zero'");
}

TEST(FitLimits, DistributionOrder) {
  std::string c = "1";
  for (int i = 0; i < 1025; ++i) c += ",0";
  EXPECT_EQ(error_of([&] {
              haze::fit::parse_distribution_file(R"({"kind":"phase_function","legendre_a":[)" + c + "]}", "p.json");
            }),
            "p.json: error: expected at most 1025 values in \"legendre_a\" (order 1024) got 1026");
  // Order 1024 itself is read.
  const auto d = haze::fit::parse_distribution_file(
      R"({"kind":"phase_function","legendre_a":[)" + c.substr(0, c.size() - 2) + "]}", "p.json");
  EXPECT_EQ(d.legendre.size(), 1025u);
}

}  // namespace
