// Interrupted renders (issue 9, item 4): cancellation keeps whole tiles, OUT.partial.exr holds
// them with their marks, and a resumed render is bit-identical to an uninterrupted one.
#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "haze/input/files.hpp"
#include "haze/renderer/image_io.hpp"
#include "haze/renderer/partial.hpp"
#include "haze/renderer/render.hpp"
#include "../support/haze_process.hpp"

namespace {

using namespace haze::renderer;
namespace fs = std::filesystem;

using haze::test::fresh_dir;

// 72×40: 5×3 tiles, the last column and row of tiles partial (8 wide, 8 high).
const char* scene_text = R"([camera]
position = [0, 1.5, 6]
look_at = [0, 0.8, 0]
resolution = [72, 40]
[medium]
sigma_s = [0.05, 0.08, 0.1]
sigma_a = 0.02
phase = "rayleigh"
[[light]]
position = [-1, 3, 0.5]
axis = [0.2, -1, 0]
intensity = [40, 35, 30]
distribution = {spot = 8}
[[light]]
position = [1.5, 0.6, -1]
intensity = 5
[[object]]
shape = "plane"
size = 20
[[object]]
shape = "sphere"
radius = 0.6
translate = [0, 0.6, 0]
segments = 16
)";

bool same_bits(const std::vector<float>& a, const std::vector<float>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0;
}

// Pixel (x, y) of the window lies in a tile marked finished.
bool in_finished_tile(const Frame& f, int x, int y) {
  const int t = Frame::tile_size, tiles_x = (f.window.width() + t - 1) / t;
  return f.tile_done[(y / t) * tiles_x + x / t] == 1;
}

struct Case {
  const char* name;
  const char* method;
  int spp;
  std::uint64_t seed;
  bool crop;
};

// Cancel after a few tiles, write the partial file, read it back and resume: the result equals
// the uninterrupted render bit for bit, and only the unfinished tiles were rendered again.
TEST(Partial, ResumedRenderIsBitIdenticalToAnUninterruptedOne) {
  const Scene scene = parse_scene(scene_text, "t.toml", ".");
  const fs::path d = fresh_dir("haze_test_partial");
  for (const Case& k : {Case{"closed-form", "closed-form", 1, 0, false},
                        Case{"closed-form crop", "closed-form", 2, 0, true},
                        Case{"mc seed 11 crop", "mc", 3, 11, true}}) {
    SCOPED_TRACE(k.name);
    RenderOptions opt;
    opt.method = k.method;
    opt.spp = k.spp;
    opt.seed = k.seed;
    opt.threads = 2;
    opt.has_crop = k.crop;
    opt.crop = {5, 60, 3, 37};  // 55×34: 4×3 tiles
    const Frame full = render(scene, opt);
    ASSERT_TRUE(full.complete());

    std::atomic<bool> cancel{false};
    opt.cancel = &cancel;
    opt.progress = [&](int done, int) {
      if (done >= 4) cancel = true;
    };
    const Frame cut = render(scene, opt);
    ASSERT_FALSE(cut.complete());
    const auto finished = std::count(cut.tile_done.begin(), cut.tile_done.end(), 1);
    EXPECT_GE(finished, 4);
    EXPECT_LT(finished, static_cast<long>(cut.tile_done.size()));
    // Every finished tile already holds its final values.
    const std::size_t nc = full.channels.size();
    for (int y = 0; y < cut.window.height(); ++y)
      for (int x = 0; x < cut.window.width(); ++x)
        if (in_finished_tile(cut, x, y)) {
          for (std::size_t c = 0; c < nc; ++c)
            ASSERT_EQ(cut.at(x, y, static_cast<int>(c)), full.at(x, y, static_cast<int>(c)));
        }

    const fs::path file = d / "out.partial.exr";
    RenderMetadata meta;
    meta.method = k.method;
    write_partial(file, cut, meta, "key " + std::string(k.name));
    const PartialFrame back = read_partial(file);
    EXPECT_EQ(back.resume_key, "key " + std::string(k.name));
    EXPECT_EQ(back.frame.tile_done, cut.tile_done);
    EXPECT_EQ(back.frame.window.x0, cut.window.x0);
    EXPECT_EQ(back.frame.window.y1, cut.window.y1);

    RenderOptions again = opt;
    again.cancel = nullptr;
    again.resume = &back.frame;
    int rendered = 0, first = -1;
    again.progress = [&](int done, int) {
      if (first < 0) first = done;
      ++rendered;
    };
    const Frame resumed = render(scene, again);
    ASSERT_TRUE(resumed.complete());
    EXPECT_EQ(rendered, static_cast<int>(cut.tile_done.size() - finished));
    EXPECT_EQ(first, finished + 1);
    EXPECT_EQ(resumed.channels, full.channels);
    EXPECT_TRUE(same_bits(resumed.pixels, full.pixels));
  }
  fs::remove_all(d);
}

TEST(Partial, CancelledBeforeStartingFinishesNoTile) {
  const Scene scene = parse_scene(scene_text, "t.toml", ".");
  std::atomic<bool> cancel{true};
  RenderOptions opt;
  opt.cancel = &cancel;
  const Frame f = render(scene, opt);
  EXPECT_EQ(f.tile_done, std::vector<std::uint8_t>(15, 0));
  EXPECT_FALSE(f.complete());
}

TEST(Partial, ResumeChecksWindowChannelsAndFile) {
  const Scene scene = parse_scene(scene_text, "t.toml", ".");
  const fs::path d = fresh_dir("haze_test_partial_checks");
  std::atomic<bool> cancel{true};
  RenderOptions opt;
  opt.cancel = &cancel;
  opt.has_crop = true;
  opt.crop = {0, 40, 0, 20};
  write_partial(d / "p.exr", render(scene, opt), RenderMetadata{}, "k");
  const PartialFrame p = read_partial(d / "p.exr");
  RenderOptions again;
  again.resume = &p.frame;
  try {
    render(scene, again);
    ADD_FAILURE() << "resumed a 40x20 window as the full frame";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "cannot resume: the partial render covers the window 0,40,0,20, this "
                           "render 0,72,0,40 (give the same --crop)");
  }
  again.has_crop = true;
  again.crop = opt.crop;
  again.method = "mc";
  try {
    render(scene, again);
    ADD_FAILURE() << "resumed closed-form channels with mc";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "cannot resume: the partial render's channels are not this render's "
                           "(give the same --method)");
  }
  // A finished image is not a partial file.
  opt.cancel = nullptr;
  write_image(d / "done.exr", render(scene, opt), RenderMetadata{});
  try {
    read_partial(d / "done.exr");
    ADD_FAILURE() << "read a complete image as a partial one";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), "cannot resume from " + (d / "done.exr").string() +
                                         ": not a partial render of haze render (no haze:partial attribute)");
  }
  fs::remove_all(d);
}

TEST(Partial, PathAndKey) {
  EXPECT_EQ(partial_path("a/render.png"), fs::path("a/render.partial.exr"));
  EXPECT_EQ(partial_path("render.exr"), fs::path("render.partial.exr"));
  const fs::path d = fresh_dir("haze_test_partial_key");
  std::ofstream(d / "s.toml") << "[camera]\n";
  const std::string a = render_key(d / "s.toml", "mc", "sampled:64", 4, 2);
  EXPECT_EQ(a.substr(0, 6), "scene ");
  EXPECT_EQ(a.substr(22), " method mc shadows sampled:64 spp 4 seed 2");
  EXPECT_NE(render_key(d / "s.toml", "mc", "sampled:64", 4, 3), a);
  std::ofstream(d / "s.toml", std::ios::app) << "vfov = 30\n";
  EXPECT_NE(render_key(d / "s.toml", "mc", "sampled:64", 4, 2), a);
  // Files the scene read: named with their hash (FNV-1a of "abc" is e71fa2190541574b).
  const SceneInput abc{"m/a.obj", 0xe71fa2190541574bull}, other{"d.json", 1};
  const std::vector<SceneInput> inputs = {abc, other};
  const std::string b = render_key(d / "s.toml", "mc", "sampled:64", 4, 2, inputs);
  EXPECT_EQ(b, render_key(d / "s.toml", "mc", "sampled:64", 4, 2) +
                   " file m/a.obj e71fa2190541574b file d.json 0000000000000001");
  EXPECT_EQ(resume_key_file_difference(b, b), "");
  const std::vector<SceneInput> changed = {abc, {"d.json", 2}}, fewer = {abc}, more = {abc, other, {"x.ply", 3}};
  EXPECT_EQ(resume_key_file_difference(b, render_key(d / "s.toml", "mc", "sampled:64", 4, 2, changed)),
            "d.json changed since the interrupted render");
  EXPECT_EQ(resume_key_file_difference(b, render_key(d / "s.toml", "mc", "sampled:64", 4, 2, fewer)),
            "d.json was read then and is not now");
  EXPECT_EQ(resume_key_file_difference(b, render_key(d / "s.toml", "mc", "sampled:64", 4, 3, more)),
            "x.ply is read now and was not then");
  // Options alone: not a file difference (the generic message names both keys).
  EXPECT_EQ(resume_key_file_difference(b, render_key(d / "s.toml", "mc", "sampled:64", 8, 2, inputs)), "");
  fs::remove_all(d);
}

// The scene records every file it reads, once each, by the name written in it.
TEST(Partial, SceneRecordsTheFilesItReads) {
  const fs::path d = fresh_dir("haze_test_scene_inputs");
  std::ofstream(d / "tri.obj") << "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
  std::ofstream(d / "d.json") << R"({"kind": "light_distribution", "legendre_b": [1]})";
  std::ofstream(d / "s.toml") << "[[light]]\nintensity = 1\ndistribution = {file = \"d.json\"}\n"
                                 "[[light]]\nintensity = 2\ndistribution = {file = \"d.json\"}\n"
                                 "[[object]]\nshape = \"mesh\"\nfile = \"tri.obj\"\n";
  const Scene s = load_scene(d / "s.toml");
  ASSERT_EQ(s.inputs.size(), 2u);
  EXPECT_EQ(s.inputs[0].name, "d.json");
  EXPECT_EQ(s.inputs[0].hash, haze::input::fnv1a(R"({"kind": "light_distribution", "legendre_b": [1]})"));
  EXPECT_EQ(s.inputs[1].name, "tri.obj");
  EXPECT_EQ(s.inputs[1].hash, haze::input::fnv1a("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"));
  EXPECT_EQ(haze::input::hash_file(d / "tri.obj"), s.inputs[1].hash);
  fs::remove_all(d);
}

}  // namespace
