// Scene limits (scene.hpp): image size, triangle count, polynomial order and file size each
// give a SceneError naming the file, line and column and what was expected, before anything is
// allocated for them.
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "haze/renderer/scene.hpp"

namespace {

namespace fs = std::filesystem;
using haze::renderer::parse_scene;
using haze::renderer::SceneError;

std::string error_of(const std::string& text, const fs::path& base = ".") {
  try {
    parse_scene(text, "s.toml", base);
  } catch (const SceneError& e) {
    return e.what();
  }
  return "";
}

// A fresh folder for this test's files.
fs::path temp_dir() {
  const fs::path d = fs::path(testing::TempDir()) /
                     ("haze_limits_" + std::string(testing::UnitTest::GetInstance()->current_test_info()->name()) +
                      "_" + std::to_string(getpid()));
  fs::create_directories(d);
  return d;
}

// A sparse file of `bytes` bytes (nothing is written, so this is quick).
void sparse_file(const fs::path& f, std::uintmax_t bytes) {
  std::ofstream(f) << "";
  fs::resize_file(f, bytes);
}

TEST(SceneLimits, ImagePixels) {
  EXPECT_EQ(error_of("[camera]\nresolution = [65536, 65536]\n"),
            "s.toml:2:14: error: camera.resolution: expected at most 67108864 pixels (width × height, e.g. "
            "8192 × 8192), got 65536 × 65536 = 4294967296\n"
            "resolution = [65536, 65536]\n"
            "             ^");
  EXPECT_EQ(error_of("[camera]\nresolution = [65537, 1]\n"),
            "s.toml:2:14: error: camera.resolution: expected [width, height], an array of 2 integers in "
            "[1, 65536], got [65537, 1]\n"
            "resolution = [65537, 1]\n"
            "             ^");
  // At the limit: accepted.
  EXPECT_EQ(error_of("[camera]\nresolution = [8192, 8192]\n"), "");
  EXPECT_EQ(error_of("[camera]\nresolution = [65536, 1024]\n"), "");
}

TEST(SceneLimits, TriangleCount) {
  // A sphere of 4096 segments has 2·4096·2047 = 16769024 triangles, within the limit of 2^24;
  // 92 segments add 8280 more, 72 too many.
  const std::string big = "[[object]]\nshape = \"sphere\"\nsegments = 4096\n";
  EXPECT_EQ(error_of(big + "[[object]]\nshape = \"sphere\"\nsegments = 92\n"),
            "s.toml:5:9: error: object[1]: expected at most 16777216 triangles in the scene, got 16777304 "
            "with this object (8280 triangles)\n"
            "shape = \"sphere\"\n"
            "        ^");
  EXPECT_EQ(error_of(big + "[[object]]\nshape = \"sphere\"\nsegments = 90\n"), "");
}

TEST(SceneLimits, PolynomialOrder) {
  std::string coefficients = "1";
  for (int i = 0; i < 1025; ++i) coefficients += ", 0";
  const std::string e = error_of("[medium]\nphase = {legendre = [" + coefficients + "]}\n");
  EXPECT_EQ(e.substr(0, e.find('\n')),
            "s.toml:2:21: error: medium.phase.legendre: expected at most 1025 coefficients (order 1024), got 1026");
  // The same limit for a distribution file written by haze fit (the message of its one reader,
  // input::parse_distribution_file, which haze fit uses too).
  const fs::path dir = temp_dir();
  std::ofstream(dir / "d.json") << R"({"kind": "light_distribution", "intensity": {"watt_per_sr": 1}, "legendre_b": [)" +
                                       coefficients + "]}";
  const std::string f = error_of("[[light]]\ndistribution = {file = \"d.json\"}\n", dir);
  EXPECT_EQ(f.substr(0, f.find('\n')),
            "s.toml:2:24: error: light[0].distribution.file: cannot read \"" + (dir / "d.json").string() +
                "\": expected at most 1025 values in \"legendre_b\" (order 1024) got 1026");
  fs::remove_all(dir);
}

TEST(SceneLimits, SphericalDistributionFilesAreRefusedWithTheReason) {
  // haze fit --form spherical writes asymmetric lights, which the render path does not take yet.
  const fs::path dir = temp_dir();
  std::ofstream(dir / "s.json") << R"({"kind": "light_distribution", "form": "spherical", "intensity": )"
                                   R"({"watt_per_sr": 1}, "degree": 1, "spherical_a": [1, 0, 0.5, 0]})";
  const std::string f = error_of("[[light]]\ndistribution = {file = \"s.json\"}\n", dir);
  EXPECT_EQ(f.substr(0, f.find('\n')),
            "s.toml:2:24: error: light[0].distribution.file: \"" + (dir / "s.json").string() +
                "\" is a spherical (asymmetric) distribution, which scenes do not support yet; expected a legendre "
                "or compact file (haze fit --form legendre, compact or auto --asymmetry-warning 1)");
  fs::remove_all(dir);
}

TEST(SceneLimits, FileSizes) {
  const fs::path dir = temp_dir();
  // Scene file above 64 MiB.
  sparse_file(dir / "big.toml", haze::renderer::max_scene_file_bytes + 1);
  try {
    haze::renderer::load_scene(dir / "big.toml");
    ADD_FAILURE() << "no error";
  } catch (const SceneError& e) {
    EXPECT_EQ(std::string(e.what()), (dir / "big.toml").string() +
                                         ": error: the scene file is 67108865 bytes; expected at most 67108864 "
                                         "bytes (64 MiB)");
  }
  // A device is not read (it would never end).
  try {
    haze::renderer::load_scene("/dev/zero");
    ADD_FAILURE() << "no error";
  } catch (const SceneError& e) {
    EXPECT_EQ(std::string(e.what()), "/dev/zero: error: the scene file is not a regular file");
  }
  // Distribution file above 64 MiB, or a device.
  sparse_file(dir / "big.json", haze::renderer::max_scene_file_bytes + 1);
  std::string e = error_of("[medium]\nphase = {file = \"big.json\"}\n", dir);
  EXPECT_EQ(e.substr(0, e.find('\n')),
            "s.toml:2:17: error: medium.phase.file: \"" + (dir / "big.json").string() +
                "\" is 67108865 bytes, above the limit of 67108864 bytes; expected a file written by haze fit "
                "(\"kind\": \"phase_function\" with a \"legendre_a\" array)");
  e = error_of("[medium]\nphase = {file = \"/dev/zero\"}\n", dir);
  EXPECT_EQ(e.substr(0, e.find('\n')),
            "s.toml:2:17: error: medium.phase.file: \"/dev/zero\" is not a regular file; expected a file written "
            "by haze fit (\"kind\": \"phase_function\" with a \"legendre_a\" array)");
  // Mesh file above 2 GiB.
  sparse_file(dir / "big.obj", haze::renderer::max_mesh_file_bytes + 1);
  e = error_of("[[object]]\nshape = \"mesh\"\nfile = \"big.obj\"\n", dir);
  EXPECT_EQ(e.substr(0, e.find('\n')),
            "s.toml:3:8: error: object[0].file: mesh " + (dir / "big.obj").string() +
                " is 2147483649 bytes; expected at most 2147483648 bytes (2 GiB)");
  fs::remove_all(dir);
}

}  // namespace
