// Images: EXR channels and metadata round-trip, previews, and failed writes leave no trace.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <sys/wait.h>

#include "haze/renderer/compare.hpp"
#include "haze/renderer/image_io.hpp"
#include "../support/haze_process.hpp"

namespace {

using namespace haze::renderer;
namespace fs = std::filesystem;

using haze::test::fresh_dir;  // per process: ctest runs these tests in parallel

Frame small_frame() {
  Frame f;
  f.full_width = 8;
  f.full_height = 6;
  f.window = {2, 5, 1, 3};
  f.channels = {"R", "G", "B", "Z"};
  for (int i = 0; i < 3 * 2; ++i)
    for (float v : {0.25f * i, 0.5f, 2.0f, 1.0f + i}) f.pixels.push_back(v);
  return f;
}

// Files in d other than `keep`.
std::vector<std::string> listing(const fs::path& d) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(d)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

TEST(ImageIo, ExrKeepsChannelsWindowAndMetadata) {
  const fs::path d = fresh_dir("haze_test_image_exr");
  RenderMetadata meta{"scene.toml", "closed-form", "sampled:64", 4, 9, 1.5, "haze test"};
  write_image(d / "a.exr", small_frame(), meta);
  const Image img = read_image(d / "a.exr");
  EXPECT_EQ(img.width, 3);
  EXPECT_EQ(img.height, 2);
  ASSERT_EQ(img.channels.size(), 4u);
  const int z = img.channel("Z"), r = img.channel("R");
  ASSERT_GE(z, 0);
  EXPECT_EQ(img.at(1, 1, r), 0.25f * 4);
  EXPECT_EQ(img.at(2, 0, z), 3.0f);
  EXPECT_EQ(img.attribute("haze:method"), "closed-form");
  EXPECT_EQ(img.attribute("haze:shadows"), "sampled:64");
  EXPECT_EQ(img.attribute("haze:scene"), "scene.toml");
  EXPECT_EQ(img.attribute("haze:version"), "haze test");
  EXPECT_EQ(img.attribute("haze:spp"), "4");
  EXPECT_EQ(listing(d), std::vector<std::string>{"a.exr"});
  fs::remove_all(d);
}

TEST(ImageIo, PngPreviewIsSrgbWithExposure) {
  const fs::path d = fresh_dir("haze_test_image_png");
  write_image(d / "a.png", small_frame(), {}, 1);  // exposure +1: ×2
  const Image img = read_image(d / "a.png");
  ASSERT_EQ(img.channels.size(), 3u);
  // R = 0.25 → 0.5 after exposure; read_image decodes sRGB to linear (8-bit rounding).
  EXPECT_NEAR(img.at(1, 0, 0), 0.5, 0.01);
  EXPECT_NEAR(img.at(0, 0, 2), 1.0, 1e-6);  // 4 → clamped
  EXPECT_NEAR(srgb_encode(0.5), 0.735357, 1e-6);
  fs::remove_all(d);
}

TEST(ImageIo, FailedWriteKeepsTheTargetAndLeavesNoTemporaryFile) {
  const fs::path d = fresh_dir("haze_test_image_fail");
  // The target is a non-empty directory: the final rename fails.
  fs::create_directories(d / "busy.exr");
  std::ofstream(d / "busy.exr" / "keep") << "x";
  EXPECT_THROW(write_image(d / "busy.exr", small_frame(), {}), std::runtime_error);
  EXPECT_EQ(listing(d), std::vector<std::string>{"busy.exr"});
  EXPECT_TRUE(fs::exists(d / "busy.exr" / "keep"));
  // An unknown extension is refused before anything is written.
  EXPECT_THROW(write_image(d / "a.tiff", small_frame(), {}), std::runtime_error);
  EXPECT_EQ(listing(d), std::vector<std::string>{"busy.exr"});
  fs::remove_all(d);
}

using haze::test::RunResult;
const auto run = haze::test::run_haze;

std::string read_bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

const char* cli_scene = R"([camera]
resolution = [24, 16]
[[light]]
position = [0, 2, 0]
intensity = 10
[[object]]
shape = "sphere"
radius = 0.5
segments = 16
)";

TEST(RenderCommand, RendersSummarisesAndCropsExactly) {
  const fs::path d = fresh_dir("haze_test_render_cli");
  std::ofstream(d / "s.toml") << cli_scene;
  const std::string scene = (d / "s.toml").string();
  RunResult r = run("render " + scene + " -o " + (d / "full.exr").string() + " -o " +
                    (d / "full.png").string() + " --threads 2");
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_EQ(r.out.rfind("haze render: 24x16, 1 spp, closed-form, shadows exact: ", 0), 0u) << r.out;
  EXPECT_NE(r.out.find("camera rays/s -> "), std::string::npos) << r.out;
  r = run("render " + scene + " -o " + (d / "crop.exr").string() + " --crop 5,17,3,11 --quiet");
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_EQ(r.out, "");
  const Image full = read_image(d / "full.exr"), crop = read_image(d / "crop.exr");
  ASSERT_EQ(crop.width, 12);
  ASSERT_EQ(crop.height, 8);
  for (int y = 0; y < 8; ++y)
    for (int x = 0; x < 12; ++x)
      for (std::size_t c = 0; c < full.channels.size(); ++c)
        ASSERT_EQ(crop.at(x, y, static_cast<int>(c)), full.at(x + 5, y + 3, static_cast<int>(c)));
  fs::remove_all(d);
}

TEST(RenderCommand, AFailedRenderKeepsTheOldImage) {
  const fs::path d = fresh_dir("haze_test_render_cli_fail");
  std::ofstream(d / "good.toml") << cli_scene;
  std::ofstream(d / "bad.toml") << "[camera]\nresolution = [24, 16]\nfov = 3\n";
  const std::string out = (d / "img.exr").string();
  ASSERT_EQ(run("render " + (d / "good.toml").string() + " -o " + out + " -q").status, 0);
  const std::string before = read_bytes(out);
  const RunResult r = run("render " + (d / "bad.toml").string() + " -o " + out);
  EXPECT_EQ(r.status, 1);
  EXPECT_EQ(r.out, (d / "bad.toml").string() +
                       ":3:1: error: unknown key 'fov' in [camera]; expected one of: position, "
                       "look_at, up, vfov, resolution\nfov = 3\n^\n");
  EXPECT_EQ(read_bytes(out), before);
  EXPECT_EQ(listing(d), (std::vector<std::string>{"bad.toml", "good.toml", "img.exr"}));
  // Bad options are usage errors, reported before rendering.
  EXPECT_EQ(run("render " + (d / "good.toml").string() + " -o " + out + " --method nope").status, 2);
  EXPECT_EQ(run("render " + (d / "good.toml").string() + " -o " + out + " --crop 1,2,3").status, 2);
  EXPECT_EQ(run("render " + (d / "good.toml").string() + " -o x.bmp").status, 2);
  EXPECT_EQ(read_bytes(out), before);
  fs::remove_all(d);
}

}  // namespace

namespace {

TEST(Compare, Figure5MetricAndStatistics) {
  Image b;
  b.width = 2;
  b.height = 1;
  b.channels = {"R", "G", "B"};
  b.pixels = {1, 1, 1, 3, 3, 3};  // mean intensity 2
  Image a = b;
  a.pixels = {1, 1, 1, 3, 3, 5};  // pixel 1: mean |diff| 2/3
  const CompareStats s = compare_images(a, b);
  EXPECT_DOUBLE_EQ(s.mean_intensity_b, 2);
  EXPECT_FLOAT_EQ(s.error[0], 0);
  EXPECT_FLOAT_EQ(s.error[1], 1.0 / 3);
  EXPECT_DOUBLE_EQ(s.max, 1.0 / 3);
  EXPECT_DOUBLE_EQ(s.mean, 1.0 / 6);
  EXPECT_DOUBLE_EQ(s.rms, std::sqrt(1.0 / 18));
  EXPECT_NEAR(s.psnr, 10 * std::log10(9 / (4.0 / 6)), 1e-12);
  EXPECT_TRUE(std::isinf(compare_images(b, b).psnr));
  Image c = b;
  c.width = 1;
  EXPECT_THROW(compare_images(c, b), std::runtime_error);
  EXPECT_EQ(error_colour(0)[2], 0.5);
  EXPECT_EQ(error_colour(2)[0], 0.9);
}

}  // namespace
