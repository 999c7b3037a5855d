// glTF 2.0 import: scenes/gltf/room.gltf (written by scenes/gltf/make_room.py) against the
// values its script puts in, worked by hand; errors by their exact text; the TOML include.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <numbers>

#include "haze/input/files.hpp"
#include "haze/renderer/render.hpp"

namespace {

using namespace haze::renderer;
using haze::Vec3;
namespace fs = std::filesystem;

const std::string room = std::string(HAZE_TEST_DATA_DIR) + "/../scenes/gltf/room.gltf";
constexpr double deg = std::numbers::pi / 180;

void expect_near(Vec3 a, Vec3 b, double tol, const std::string& what) {
  EXPECT_NEAR(a.x, b.x, tol) << what;
  EXPECT_NEAR(a.y, b.y, tol) << what;
  EXPECT_NEAR(a.z, b.z, tol) << what;
}

TEST(Gltf, RoomHasTheScriptsGeometryCameraLightsAndColours) {
  const Scene s = load_gltf(room);
  ASSERT_EQ(s.objects.size(), 3u);
  EXPECT_EQ(s.objects[0].mesh.triangles.size(), 2u);
  EXPECT_EQ(s.objects[1].mesh.triangles.size(), 12u);
  EXPECT_EQ(s.objects[2].mesh.triangles.size(), 12u);
  // baseColorFactor (float32 in no way: JSON numbers).
  EXPECT_EQ(s.objects[0].albedo[0], 0.6);
  EXPECT_EQ(s.objects[0].albedo[2], 0.55);
  EXPECT_EQ(s.objects[1].albedo[1], 0.3);
  // Box corner (0.5, 0.5, 0.5), vertex 7: scale (0.6, 1, 0.6), turn 30° about y, move (0.8, 0.5, 0).
  const double c = std::cos(30 * deg), sn = std::sin(30 * deg);
  expect_near(s.objects[1].mesh.positions[7], {0.8 + c * 0.3 + sn * 0.3, 1.0, -sn * 0.3 + c * 0.3}, 1e-7, "box");
  // Pillar corner under its parent: scale (0.3, 2, 0.3), move (0, 1, 0), then the parent's (−1.5, 0, −0.5).
  expect_near(s.objects[2].mesh.positions[7], {-1.35, 2, -0.35}, 1e-7, "pillar");
  expect_near(s.objects[2].mesh.positions[0], {-1.65, 0, -0.65}, 1e-7, "pillar");
  // Camera at (0, 2, 7) turned −12° about x; yfov 0.7 rad; aspect 1.5 at 480 rows.
  expect_near(s.camera.position, {0, 2, 7}, 1e-15, "camera");
  const Vec3 view = haze::normalized(s.camera.look_at - s.camera.position);
  expect_near(view, {0, -std::sin(12 * deg), -std::cos(12 * deg)}, 1e-12, "view");
  EXPECT_NEAR(s.camera.vfov, 0.7 / deg, 1e-12);
  EXPECT_EQ(s.camera.width, 720);
  EXPECT_EQ(s.camera.height, 480);
  // Lights: candela × colour / 683 lm/W.
  ASSERT_EQ(s.lights.size(), 2u);
  EXPECT_EQ(s.lights[0].name, "Lamp");
  expect_near(s.lights[0].position, {2, 3, 2}, 1e-15, "lamp");
  EXPECT_NEAR(s.lights[0].intensity[1], 3000 * 0.9 / 683, 1e-12);
  EXPECT_EQ(s.lights[0].distribution(-0.7), 1);
  EXPECT_EQ(s.lights[1].name, "Spot");
  expect_near(s.lights[1].axis, {0, -1, 0}, 1e-12, "spot axis");
  EXPECT_NEAR(s.lights[1].intensity[0], 20000.0 / 683, 1e-12);
  const double co = std::cos(0.45), ci = std::cos(0.2);
  for (double x : {-1.0, 0.0, co - 1e-9, co + 0.01, 0.5 * (co + ci), ci - 1e-3, ci + 1e-9, 0.999, 1.0}) {
    const double t = std::clamp((x - co) / (ci - co), 0.0, 1.0);
    EXPECT_NEAR(s.lights[1].distribution(x), t * t, 1e-12) << x;
  }
  // What it ignores, once each, by name; the file is an input of the scene.
  ASSERT_EQ(s.notes.size(), 1u);
  EXPECT_EQ(s.notes[0], room + ": note: ignored (not modelled by haze): camera clipping planes (znear, zfar), "
                               "metallic-roughness (materials beyond the base colour)");
  ASSERT_EQ(s.inputs.size(), 1u);
  EXPECT_EQ(s.inputs[0].name, "room.gltf");
  EXPECT_EQ(s.inputs[0].hash, haze::input::hash_file(room));
}

// glTF's spot falloff with inner = outer: the spec's 0.001 floor on cos inner − cos outer.
TEST(Gltf, SpotFalloffIsTheSpecsFormulaExactly) {
  for (auto [inner, outer] : {std::pair{0.0, 0.7853981634}, {0.3, 0.31}, {0.5, 0.5000001}, {1.0, 1.5}}) {
    const auto d = gltf_spot(inner, outer);
    const double scale = 1 / std::max(0.001, std::cos(inner) - std::cos(outer)), offset = -std::cos(outer) * scale;
    for (int i = 0; i <= 2000; ++i) {
      const double x = -1 + i / 1000.0;
      const double a = std::clamp(x * scale + offset, 0.0, 1.0);
      EXPECT_NEAR(d(x), a * a, 1e-9) << inner << " " << outer << " " << x;
    }
  }
}

fs::path write(const fs::path& dir, const std::string& name, const std::string& text) {
  fs::create_directories(dir);
  std::ofstream(dir / name) << text;
  return dir / name;
}

std::string gltf_error(const fs::path& file) {
  try {
    load_gltf(file);
  } catch (const SceneError& e) {
    return e.what();
  }
  return "";
}

TEST(Gltf, ErrorsNameTheFileAndTheJsonPointer) {
  const fs::path d = fs::temp_directory_path() / "haze_test_gltf_errors";
  const std::string head = R"({"asset": {"version": "2.0"}, )";
  auto f = write(d, "a.gltf", head + R"("scene": 0, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 3}]})");
  EXPECT_EQ(gltf_error(f), f.string() + ": error: /nodes/0/mesh: expected a mesh index below 0, got 3");
  f = write(d, "b.gltf", head + R"("scenes": [{"nodes": [0, 4]}], "nodes": [{}]})");
  EXPECT_EQ(gltf_error(f), f.string() + ": error: /scenes/0/nodes/1: expected a node index below 1, got 4");
  // POSITION given as an unsigned-short SCALAR accessor.
  f = write(d, "c.gltf", head + R"("scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}],
      "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
      "accessors": [{"bufferView": 0, "componentType": 5123, "count": 3, "type": "SCALAR"}],
      "bufferViews": [{"buffer": 0, "byteLength": 6}],
      "buffers": [{"byteLength": 6, "uri": "data:application/octet-stream;base64,AAABAAIA"}]})");
  EXPECT_EQ(gltf_error(f), f.string() + ": error: /accessors/0: expected a float VEC3 accessor, got componentType "
                                        "5123 type 65");
  f = write(d, "d.gltf", "{ not json");
  const std::string not_gltf = f.string() + ": error: not a readable glTF 2.0 file: ";
  EXPECT_EQ(gltf_error(f).substr(0, not_gltf.size()), not_gltf);
  // A glTF file without lights cannot be rendered alone.
  f = write(d, "e.gltf", head + R"("scenes": [{"nodes": []}]})");
  try {
    load_scene(f);
    ADD_FAILURE() << "a glTF file without lights was accepted";
  } catch (const SceneError& e) {
    EXPECT_EQ(std::string(e.what()), f.string() + ": error: the glTF file has no point or spot light "
                                                  "(KHR_lights_punctual); expected at least one (without a light "
                                                  "every pixel is the background)");
  }
  fs::remove_all(d);
}

TEST(Gltf, TomlIncludeAddsMediumResolutionAndDistributions) {
  const Scene s = load_scene(std::string(HAZE_TEST_DATA_DIR) + "/../scenes/gltf/room.toml");
  EXPECT_EQ(s.camera.width, 480);
  EXPECT_EQ(s.camera.height, 320);
  expect_near(s.camera.position, {0, 2, 7}, 1e-15, "camera from glTF");
  EXPECT_EQ(s.medium.sigma_s[2], 0.08);
  ASSERT_EQ(s.lights.size(), 2u);
  // Spot: the scene's compact cone, the glTF intensity and place.
  EXPECT_NEAR(s.lights[1].distribution(0.95), std::pow(0.95, 12), 1e-14);
  EXPECT_EQ(s.lights[1].distribution(0.85), 0);
  EXPECT_NEAR(s.lights[1].intensity[0], 20000.0 / 683, 1e-12);
  expect_near(s.lights[1].position, {-1, 4, 1}, 1e-15, "spot");
  EXPECT_EQ(s.lights[0].distribution(0.2), 1);
  ASSERT_EQ(s.inputs.size(), 1u);
  EXPECT_EQ(s.inputs[0].name, "room.gltf");
  // A light name the glTF file does not have, and a glTF file with an error, at the include.
  const fs::path d = fs::temp_directory_path() / "haze_test_gltf_include";
  fs::create_directories(d);
  fs::copy_file(room, d / "room.gltf", fs::copy_options::overwrite_existing);
  std::string err;
  try {
    parse_scene("include = \"room.gltf\"\n[[light]]\ngltf = \"Sun\"\nintensity = 2\n", "s.toml", d);
  } catch (const SceneError& e) {
    err = e.what();
  }
  EXPECT_EQ(err, "s.toml:3:8: error: light[0].gltf: no light named \"Sun\" in the included glTF file; expected one "
                 "of: \"Lamp\", \"Spot\"\n"
                 "gltf = \"Sun\"\n"
                 "       ^");
  write(d, "bad.gltf", R"({"asset": {"version": "2.0"}, "scenes": [{"nodes": [2]}]})");
  err.clear();
  try {
    parse_scene("include = \"bad.gltf\"\n[[light]]\n", "s.toml", d);
  } catch (const SceneError& e) {
    err = e.what();
  }
  EXPECT_EQ(err, "s.toml:1:11: error: include: " + (d / "bad.gltf").string() +
                     ": error: /scenes/0/nodes/0: expected a node index below 0, got 2\n"
                     "include = \"bad.gltf\"\n"
                     "          ^");
  fs::remove_all(d);
}

// The glTF scene alone renders: finite, lit where the spot meets the ground.
TEST(Gltf, RoomRendersAlone) {
  const Scene s = load_scene(room);
  RenderOptions opt;
  opt.has_crop = true;
  opt.crop = {100, 260, 280, 360};  // the spot's pool on the ground
  const Frame f = render(s, opt);
  double sum = 0;
  for (int y = 0; y < f.window.height(); ++y)
    for (int x = 0; x < f.window.width(); ++x) {
      ASSERT_TRUE(std::isfinite(f.at(x, y, 0)));
      sum += f.at(x, y, 6);  // surface.R
    }
  EXPECT_GT(sum, 0);
}

}  // namespace

namespace {

// The binary container: room.gltf's JSON in a .glb (12-byte header, one JSON chunk padded with
// spaces, buffers still as data URIs) reads as the same scene.
TEST(Gltf, GlbReadsAsTheSameScene) {
  std::ifstream in(room, std::ios::binary);
  std::string json((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  while (json.size() % 4) json += ' ';
  auto u32 = [](std::uint32_t v) { return std::string(reinterpret_cast<const char*>(&v), 4); };
  const std::string glb = "glTF" + u32(2) + u32(static_cast<std::uint32_t>(12 + 8 + json.size())) +
                          u32(static_cast<std::uint32_t>(json.size())) + "JSON" + json;
  const fs::path d = fs::temp_directory_path() / "haze_test_glb";
  const fs::path f = write(d, "room.glb", glb);
  const Scene a = load_gltf(room), b = load_scene(f);
  ASSERT_EQ(b.objects.size(), a.objects.size());
  for (std::size_t i = 0; i < a.objects.size(); ++i) {
    EXPECT_EQ(b.objects[i].mesh.triangles, a.objects[i].mesh.triangles);
    ASSERT_EQ(b.objects[i].mesh.positions.size(), a.objects[i].mesh.positions.size());
    for (std::size_t k = 0; k < a.objects[i].mesh.positions.size(); ++k)
      EXPECT_EQ(b.objects[i].mesh.positions[k].y, a.objects[i].mesh.positions[k].y);
  }
  ASSERT_EQ(b.lights.size(), 2u);
  EXPECT_EQ(b.lights[1].intensity[0], a.lights[1].intensity[0]);
  EXPECT_EQ(b.camera.vfov, a.camera.vfov);
  fs::remove_all(d);
}

}  // namespace

namespace {

// End to end: the glTF room renders as the same scene written by hand in TOML from the
// script's values (primitives with Euler angles, W/sr, the spot's falloff as two power pieces),
// so transforms, camera, lights and colours are all imported as the script meant them.
TEST(Gltf, RoomRendersAsTheSameSceneWrittenInToml) {
  const double c12 = std::cos(12 * deg), s12 = std::sin(12 * deg);
  const double co = std::cos(0.45), ci = std::cos(0.2), k = 1 / ((ci - co) * (ci - co));
  char toml[4096];
  std::snprintf(toml, sizeof toml, R"(
[camera]
position = [0, 2, 7]
look_at = [0, %.17g, %.17g]
up = [0, %.17g, %.17g]
vfov = %.17g
resolution = [720, 480]
[[light]]
position = [2, 3, 2]
intensity = [%.17g, %.17g, %.17g]
[[light]]
position = [-1, 4, 1]
axis = [0, -1, 0]
intensity = %.17g
distribution = {pieces = [{from = %.17g, to = %.17g, power = [%.17g, %.17g, %.17g]}, {from = %.17g, to = 1, power = [1]}]}
[[object]]
shape = "plane"
size = 10
albedo = [0.6, 0.6, 0.55]
[[object]]
shape = "box"
scale = [0.6, 1, 0.6]
rotate = [0, 30, 0]
translate = [0.8, 0.5, 0]
albedo = [0.8, 0.3, 0.2]
[[object]]
shape = "box"
scale = [0.3, 2, 0.3]
translate = [-1.5, 1, -0.5]
albedo = [0.8, 0.3, 0.2]
)",
                2 - s12, 7 - c12, c12, -s12, 0.7 / deg, 3000 / 683.0, 2700 / 683.0, 2400 / 683.0, 20000 / 683.0, co,
                ci, co * co * k, -2 * co * k, k, ci);
  const Scene by_hand = parse_scene(toml, "room.toml", "."), imported = load_gltf(room);
  RenderOptions opt;
  opt.has_crop = true;
  opt.crop = {0, 720, 160, 400};  // the spot's pool, the boxes, their shadows, the lamp's glow
  const Frame a = render(by_hand, opt), b = render(imported, opt);
  int differ = 0;
  double sum = 0, total = 0;
  for (int y = 0; y < a.window.height(); ++y)
    for (int x = 0; x < a.window.width(); ++x)
      for (int ch = 0; ch < 3; ++ch) {
        const double u = a.at(x, y, ch), v = b.at(x, y, ch);
        sum += std::abs(u - v);
        total += u;
        differ += std::abs(u - v) > 1e-5 * (std::abs(u) + 1e-6);
      }
  // Single-precision geometry through two routes (quaternions, Euler angles): at most a few
  // rays grazing an edge may land on the other side.
  EXPECT_LE(differ, 20) << "of " << a.window.width() * a.window.height() * 3;
  EXPECT_LT(sum / total, 1e-5);
  EXPECT_GT(total, 0);
}

}  // namespace
