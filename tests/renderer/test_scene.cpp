// Scene files: defaults, every form of value, and errors asserted by their exact text.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>

#include "haze/renderer/scene.hpp"

namespace {

using haze::renderer::parse_scene;
using haze::renderer::Scene;
using haze::renderer::SceneError;

Scene parse(const std::string& text) { return parse_scene(text, "s.toml", "."); }

// The text of the SceneError thrown for `text` ("" if none).
std::string error_of(const std::string& text, const std::filesystem::path& base = ".") {
  try {
    parse_scene(text, "s.toml", base);
  } catch (const SceneError& e) {
    return e.what();
  }
  return "";
}

TEST(Scene, EmptyTextGivesDefaults) {
  const Scene s = parse("");
  EXPECT_EQ(s.camera.width, 320);
  EXPECT_EQ(s.camera.height, 240);
  EXPECT_EQ(s.camera.vfov, 45);
  EXPECT_EQ(s.medium.sigma_s[0], 0.1);
  EXPECT_EQ(s.medium.sigma_a[2], 0);
  EXPECT_NEAR(s.medium.phase(0.3), 1 / (4 * std::numbers::pi), 1e-15);
  EXPECT_TRUE(s.lights.empty());
  EXPECT_TRUE(s.objects.empty());
  EXPECT_EQ(s.background[1], 0);
}

TEST(Scene, ReadsEveryTable) {
  const Scene s = parse(R"(
background = 0.5
[camera]
position = [1, 2, 3]
look_at = [0, 0, 0]
up = [0, 0, 2]
vfov = 30
resolution = [64, 32]
[medium]
sigma_s = [0.1, 0.2, 0.3]
sigma_a = 0.05
phase = "rayleigh"
[[light]]
position = [0, 4, 0]
intensity = [10, 20, 30]
axis = [0, -2, 0]
distribution = {spot = 4}
[[light]]
[[object]]
shape = "box"
size = [2, 4, 6]
translate = [1, 0, 0]
albedo = [0.1, 0.2, 0.3]
[[object]]
shape = "sphere"
radius = 2
segments = 8
[[object]]
shape = "plane"
size = [3, 5]
scale = 2
)");
  EXPECT_EQ(s.background[2], 0.5);
  EXPECT_EQ(s.camera.position.z, 3);
  EXPECT_EQ(s.camera.up.z, 1);  // normalised
  EXPECT_EQ(s.camera.width, 64);
  EXPECT_EQ(s.camera.height, 32);
  EXPECT_EQ(s.medium.sigma_t()[2], 0.35);
  EXPECT_NEAR(s.medium.phase(1), 3 / (8 * std::numbers::pi), 1e-14);
  ASSERT_EQ(s.lights.size(), 2u);
  EXPECT_EQ(s.lights[0].axis.y, -1);
  EXPECT_NEAR(s.lights[0].distribution(0.5), 0.0625, 1e-14);
  EXPECT_EQ(s.lights[0].intensity[1], 20);
  EXPECT_EQ(s.lights[1].intensity[0], 1);
  ASSERT_EQ(s.objects.size(), 3u);
  EXPECT_EQ(s.objects[0].mesh.triangles.size(), 12u);
  double max_x = -1e9;
  for (const auto& p : s.objects[0].mesh.positions) max_x = std::max(max_x, p.x);
  EXPECT_DOUBLE_EQ(max_x, 2);
  EXPECT_EQ(s.objects[0].albedo[1], 0.2);
  EXPECT_EQ(s.objects[1].mesh.triangles.size(), 2u * 8 + 2u * 8 * 2);
  double max_z = -1e9;
  for (const auto& p : s.objects[2].mesh.positions) max_z = std::max(max_z, p.z);
  EXPECT_DOUBLE_EQ(max_z, 5);
}

TEST(Scene, PhaseForms) {
  auto phase_at = [](const std::string& value, double mu) {
    return parse("[medium]\nphase = " + value + "\n").medium.phase(mu);
  };
  const double four_pi = 4 * std::numbers::pi;
  EXPECT_NEAR(phase_at("{legendre = [1, 0.9]}", 1), 1.9 / four_pi, 1e-14);
  // power is the polynomial as written (as in haze airlight queries): Φ(0.5) = 1 + 3·0.25.
  EXPECT_NEAR(phase_at("{power = [1, 0, 3]}", 0.5), 1.75, 1e-14);
  EXPECT_NEAR(phase_at("{power = [0.0795774715459477]}", -0.3), 0.0795774715459477, 1e-16);
  EXPECT_NEAR(phase_at("{pieces = [{from = -1, to = 0, power = [0.1]}, {from = 0, to = 1, power = [0.05, 0.1]}]}", 0.5),
              0.1, 1e-15);
  // HG with order 1: (1 + 3g μ)/(4π).
  EXPECT_NEAR(phase_at("{hg = 0.5, order = 1}", 1), 2.5 / four_pi, 1e-14);
  const double exact = haze::airlight::phase::henyey_greenstein_value(0.5, 0.3);
  EXPECT_NEAR(phase_at("{hg = 0.5}", 0.3), exact, 2e-4 * exact * 10);
  EXPECT_NEAR(phase_at("{hg = 0.5, tol = 1e-6}", 0.3), exact, 1e-5 * exact);
  EXPECT_GT(phase_at("\"murky-mie\"", 1), phase_at("\"hazy-mie\"", 1));
  // Forms of the grammar shared with haze airlight (haze/input/grammar.hpp): pieces, for phases
  // and lights, and power for lights.
  EXPECT_NEAR(phase_at("{pieces = [{from = 0, to = 1, legendre = [1, 0.9]}]}", 1), 1.9 / four_pi, 1e-14);
  EXPECT_EQ(phase_at("{pieces = [{from = 0, to = 1, legendre = [1, 0.9]}]}", -0.5), 0);
  const Scene s = parse("[[light]]\ndistribution = {power = [0, 0, 2]}\n");
  EXPECT_NEAR(s.lights[0].distribution(0.5), 0.5, 1e-15);
  EXPECT_EQ(s.lights[0].distribution_name, "power order 2");
}

TEST(Scene, DistributionFromFile) {
  const auto dir = std::filesystem::temp_directory_path() / "haze_test_scene_dist";
  std::filesystem::create_directories(dir);
  // The format `haze fit` writes (fit/include/haze/fit/distribution_file.hpp).
  std::ofstream(dir / "d.json") << R"({"kind": "light_distribution", "legendre_b": [1, 0.5],
                                       "intensity": {"candela": 683, "watt_per_sr": 1.25}})";
  std::ofstream(dir / "p.json") << R"({"kind": "phase_function", "legendre_a": [1, 0.9]})";
  const Scene s = parse_scene(
      "[medium]\nphase = {file = \"p.json\"}\n[[light]]\ndistribution = {file = \"d.json\"}\n"
      "[[light]]\nintensity = 3\ndistribution = {file = \"d.json\"}\n",
      "s.toml", dir);
  EXPECT_NEAR(s.lights[0].distribution(1), 1.5, 1e-15);
  EXPECT_EQ(s.lights[0].intensity[1], 1.25);  // from the file
  EXPECT_EQ(s.lights[1].intensity[1], 3);     // the scene's value wins
  EXPECT_NEAR(s.medium.phase(1), 1.9 / (4 * std::numbers::pi), 1e-15);
  EXPECT_EQ(error_of("[[light]]\ndistribution = {file = \"p.json\"}\n", dir),
            "s.toml:2:24: error: light[0].distribution.file: cannot read \"" + (dir / "p.json").string() +
                "\": expected a file written by haze fit with \"kind\": \"light_distribution\" got "
                "'phase_function'\n"
                "distribution = {file = \"p.json\"}\n"
                "                       ^");
  // A JSON syntax error: its line and column in the distribution file.
  std::ofstream(dir / "bad.json") << "{\"kind\": \"light_distribution\",\n \"legendre_b\": [1, 0.5,]}";
  EXPECT_EQ(error_of("[[light]]\ndistribution = {file = \"bad.json\"}\n", dir),
            "s.toml:2:24: error: light[0].distribution.file: cannot read \"" + (dir / "bad.json").string() +
                "\" at line 2, column 24: expected a JSON distribution file got a JSON syntax error\n"
                "distribution = {file = \"bad.json\"}\n"
                "                       ^");
  // A file without "intensity": accepted when the light gives one, refused otherwise.
  std::ofstream(dir / "bare.json") << R"({"kind": "light_distribution", "legendre_b": [1, 0.25]})";
  const Scene bare = parse_scene("[[light]]\nintensity = [2, 3, 4]\ndistribution = {file = \"bare.json\"}\n", "s.toml", dir);
  EXPECT_NEAR(bare.lights[0].distribution(1), 1.25, 1e-15);
  EXPECT_EQ(bare.lights[0].intensity[2], 4);
  EXPECT_EQ(error_of("[[light]]\ndistribution = {file = \"bare.json\"}\n", dir),
            "s.toml:2:16: error: light[0].distribution: \"bare.json\" gives no \"intensity\": {\"watt_per_sr\": "
            "...}; expected intensity = I (W/sr, a number or [r, g, b]) in this [[light]], or a file with watt_per_sr\n"
            "distribution = {file = \"bare.json\"}\n"
            "               ^");
  // A malformed "intensity" is still an error.
  std::ofstream(dir / "badi.json") << R"({"kind": "light_distribution", "legendre_b": [1], "intensity": 3})";
  EXPECT_EQ(error_of("[[light]]\nintensity = 1\ndistribution = {file = \"badi.json\"}\n", dir),
            "s.toml:3:24: error: light[0].distribution.file: cannot read \"" + (dir / "badi.json").string() +
                "\": expected \"intensity\": {\"watt_per_sr\": number} got '3'\n"
                "distribution = {file = \"badi.json\"}\n"
                "                       ^");
  std::filesystem::remove_all(dir);
}

// Every distribution form a haze airlight query accepts, inline in a scene, against its
// definition evaluated by hand.
TEST(Scene, EveryDistributionFormInline) {
  auto light_with = [](const std::string& value) {
    return parse("[[light]]\ndistribution = " + value + "\n").lights.at(0).distribution;
  };
  const auto ball = light_with("\"light-ball\"");
  EXPECT_GT(ball(0.0), 0);
  const auto spot = light_with("{spot = 4}");
  EXPECT_NEAR(spot(0.5), 0.0625, 1e-15);
  EXPECT_NEAR(spot(-0.5), 0.0625, 1e-15);  // ς^n with n even lights both ways
  // Compact cone: ς^3 on [0.8, 1], zero below (an odd exponent is fine with a cutoff).
  const auto cone = light_with("{spot = 3, cutoff = 0.8}");
  EXPECT_NEAR(cone(0.9), 0.729, 1e-14);
  EXPECT_EQ(cone(0.79), 0);
  EXPECT_EQ(cone(-0.9), 0);
  const auto one_sided = light_with("{spot = 2, cutoff = 0}");
  EXPECT_NEAR(one_sided(0.5), 0.25, 1e-15);
  EXPECT_EQ(one_sided(-0.5), 0);
  // D = Σ b_n P_n: 1 + 0.5 P_1 + 0.25 P_2 at ς = 0.6, P_2 = (3·0.36 − 1)/2 = 0.04.
  EXPECT_NEAR(light_with("{legendre = [1, 0.5, 0.25]}")(0.6), 1 + 0.3 + 0.01, 1e-14);
  EXPECT_NEAR(light_with("{power = [0.5, 0, 0, 2]}")(0.5), 0.75, 1e-15);
  // Pieces, legendre and power, zero where no piece covers the cosine.
  const auto pieces = light_with("{pieces = [{from = -1, to = -0.5, legendre = [1, 1]}, {from = 0.5, to = 1, power = [0, 2]}]}");
  EXPECT_NEAR(pieces(0.75), 1.5, 1e-15);
  EXPECT_NEAR(pieces(-0.75), 0.25, 1e-15);
  EXPECT_EQ(pieces(0.0), 0);
}

TEST(Scene, MeshFromObjFile) {
  const auto dir = std::filesystem::temp_directory_path() / "haze_test_scene_mesh";
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "quad.obj") << "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n";
  const Scene s = parse_scene(
      "[[object]]\nshape = \"mesh\"\nfile = \"quad.obj\"\ntranslate = [0, 0, 5]\n", "s.toml", dir);
  ASSERT_EQ(s.objects.size(), 1u);
  EXPECT_EQ(s.objects[0].mesh.triangles.size(), 2u);
  EXPECT_EQ(s.objects[0].mesh.positions[2].z, 5);
  std::ofstream(dir / "tri.ply") << "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n"
                                    "property float y\nproperty float z\nelement face 1\n"
                                    "property list uchar int vertex_indices\nend_header\n"
                                    "0 0 0\n2 0 0\n0 2 0\n3 0 1 2\n";
  const Scene p = parse_scene("[[object]]\nshape = \"mesh\"\nfile = \"tri.ply\"\nscale = 0.5\n",
                              "s.toml", dir);
  ASSERT_EQ(p.objects[0].mesh.triangles.size(), 1u);
  EXPECT_EQ(p.objects[0].mesh.positions[1].x, 1);
  EXPECT_EQ(error_of("[[object]]\nshape = \"mesh\"\nfile = \"nope.obj\"\n", dir),
            "s.toml:3:8: error: object[0].file: no such file: " + (dir / "nope.obj").string() +
                "\n"
                "file = \"nope.obj\"\n"
                "       ^");
  std::filesystem::remove_all(dir);
}

TEST(SceneErrors, TomlSyntax) {
  EXPECT_EQ(error_of("[camera]\nvfov = = 3\n"),
            "s.toml:2:8: error: invalid TOML: Error while parsing value: could not determine value "
            "type\n"
            "vfov = = 3\n"
            "       ^");
}

TEST(SceneErrors, UnknownKeysAreListedOneByOne) {
  EXPECT_EQ(error_of("[camera]\nfov = 30\n\n[[light]]\ncolour = [1, 0, 0]\n"
                     "intensity = 2\nsize = 3\n"),
            "s.toml:2:1: error: unknown key 'fov' in [camera]; expected one of: position, "
            "look_at, up, vfov, resolution\n"
            "fov = 30\n"
            "^\n"
            "s.toml:5:1: error: unknown key 'colour' in [[light]]; expected one of: position, "
            "intensity, axis, distribution\n"
            "colour = [1, 0, 0]\n"
            "^\n"
            "s.toml:7:1: error: unknown key 'size' in [[light]]; expected one of: position, "
            "intensity, axis, distribution\n"
            "size = 3\n"
            "^");
}

TEST(SceneErrors, UnknownTopLevelTable) {
  EXPECT_EQ(error_of("[render]\nspp = 4\n"),
            "s.toml:1:2: error: unknown key 'render' in the scene; expected one of: include, camera, "
            "medium, background, light, object\n"
            "[render]\n"
            " ^");
}

TEST(SceneErrors, UnusedKeyOfAnotherShape) {
  EXPECT_EQ(error_of("[[object]]\nshape = \"box\"\nradius = 2\n"),
            "s.toml:3:1: error: key 'radius' is not used by shape \"box\"; expected one of: "
            "shape, albedo, translate, rotate, scale, size\n"
            "radius = 2\n"
            "^");
}

TEST(SceneErrors, WrongTypesSayWhatWasExpected) {
  EXPECT_EQ(error_of("[camera]\nposition = [1, 2]\nvfov = \"wide\"\nresolution = [0, 10]\n"),
            "s.toml:2:12: error: camera.position: expected [x, y, z], an array of 3 numbers, "
            "got an array of 2 values\n"
            "position = [1, 2]\n"
            "           ^\n"
            "s.toml:3:8: error: camera.vfov: expected a number in (0, 180) degrees, got a string\n"
            "vfov = \"wide\"\n"
            "       ^\n"
            "s.toml:4:14: error: camera.resolution: expected [width, height], an array of 2 "
            "integers in [1, 65536], got [0, 10]\n"
            "resolution = [0, 10]\n"
            "             ^");
}

TEST(SceneErrors, MediumValues) {
  EXPECT_EQ(error_of("[medium]\nsigma_s = -1\nphase = \"fog\"\n"),
            "s.toml:2:11: error: medium.sigma_s: expected a number ≥ 0 or [r, g, b], an array "
            "of 3 numbers ≥ 0, got a negative or non-finite value\n"
            "sigma_s = -1\n"
            "          ^\n"
            "s.toml:3:9: error: medium.phase: unknown phase function \"fog\"; expected "
            "\"isotropic\", \"rayleigh\", \"hazy-mie\", \"murky-mie\", {legendre = [...]}, "
            "{power = [...]}, {hg = g, order = N}, {hg = g, tol = t}, {pieces = [...]} or {file = \"fit.json\"}\n"
            "phase = \"fog\"\n"
            "        ^");
  EXPECT_EQ(error_of("[medium]\nphase = {hg = 0.5, order = 4, tol = 1e-3}\n"),
            "s.toml:2:37: error: medium.phase: expected either order or tol with hg, not both\n"
            "phase = {hg = 0.5, order = 4, tol = 1e-3}\n"
            "                                    ^");
  EXPECT_EQ(error_of("[medium]\nphase = {legendre = [1], order = 3}\n"),
            "s.toml:2:26: error: key 'order' is not used with legendre; expected one of: legendre\n"
            "phase = {legendre = [1], order = 3}\n"
            "                         ^");
}

// The former scene meaning of a phase power, (1/4π) Σ p_n μ^n: coefficients of a normalised
// phase written for it integrate to 4π under today's meaning and are refused with a note.
TEST(SceneErrors, PhasePowerOfTheFormerMeaning) {
  const std::string note =
      ": ∫Φ dω = 4π, the coefficients of the former scene meaning Φ = (1/4π) Σ p_n μ^n; {power = [...]} is "
      "now the polynomial as written, Φ(μ) = Σ p_n μ^n in 1/sr (as in haze airlight): expected coefficients "
      "with ∫Φ dω = 1 (divide each by 4π) or {legendre = [...]}\n";
  // Isotropic, [1]; Rayleigh 3/4 (1 + μ²) in the former meaning, [0.75, 0, 0.75].
  EXPECT_EQ(error_of("[medium]\nphase = {power = [1]}\n"),
            "s.toml:2:18: error: medium.phase.power" + note + "phase = {power = [1]}\n                 ^");
  EXPECT_EQ(error_of("[medium]\nphase = {power = [0.75, 0, 0.75]}\n"),
            "s.toml:2:18: error: medium.phase.power" + note + "phase = {power = [0.75, 0, 0.75]}\n                 ^");
  EXPECT_EQ(error_of("[medium]\nphase = {pieces = [{from = -1, to = 0, power = [1]}, {from = 0, to = 1, power = [0, 2]}]}\n"),
            "s.toml:2:19: error: medium.phase.pieces" + note +
                "phase = {pieces = [{from = -1, to = 0, power = [1]}, {from = 0, to = 1, power = [0, 2]}]}\n"
                "                  ^");
  // Not 4π: accepted, as written (∫ = 2π·2·1.01).
  EXPECT_NEAR(parse("[medium]\nphase = {power = [1.01]}\n").medium.phase(0.2), 1.01, 1e-15);
}

TEST(SceneErrors, LightValues) {
  EXPECT_EQ(error_of("[[light]]\naxis = [0, 0, 0]\ndistribution = {spot = 3}\n"),
            "s.toml:2:8: error: light[0].axis: expected a non-zero direction [x, y, z], got [0, 0, 0]\n"
            "axis = [0, 0, 0]\n"
            "       ^\n"
            "s.toml:3:24: error: light[0].distribution.spot: expected an even exponent (ς^n with "
            "n odd is negative behind the light; add cutoff = 0 for a one-sided spot), got 3\n"
            "distribution = {spot = 3}\n"
            "                       ^");
  EXPECT_EQ(error_of("[light]\nposition = [0, 0, 0]\n"),
            "s.toml:1:1: error: light: expected an array of tables [[light]], got a table\n"
            "[light]\n"
            "^");
}

TEST(SceneErrors, ObjectValues) {
  EXPECT_EQ(error_of("[[object]]\nalbedo = 0.5\n[[object]]\nshape = \"cone\"\n"),
            "s.toml:1:1: error: missing key 'shape' in [[object]]; expected shape = \"plane\", "
            "\"box\", \"sphere\" or \"mesh\"\n"
            "[[object]]\n"
            "^\n"
            "s.toml:4:9: error: object[1].shape: unknown shape \"cone\"; expected \"plane\", "
            "\"box\", \"sphere\" or \"mesh\"\n"
            "shape = \"cone\"\n"
            "        ^");
}

// The text of the SceneError load_scene throws for a file holding `text` ("" if none).
std::string load_error(const std::string& name, const std::string& text) {
  const auto dir = std::filesystem::temp_directory_path() / "haze_test_scene_load";
  std::filesystem::create_directories(dir);
  std::ofstream(dir / name) << text;
  std::string out;
  try {
    haze::renderer::load_scene(dir / name);
  } catch (const SceneError& e) {
    out = e.what();
  }
  std::filesystem::remove_all(dir);
  const std::string prefix = (dir / name).string();
  if (out.compare(0, prefix.size(), prefix) == 0) out = name + out.substr(prefix.size());
  return out;
}

// A scene file to render must say something: not empty, with a light, in TOML.
TEST(SceneErrors, EmptyLightlessAndNotToml) {
  EXPECT_EQ(load_error("e.toml", ""),
            "e.toml:1:1: error: the scene file is empty; expected a TOML scene with at least one [[light]]\n"
            "\n"
            "^");
  EXPECT_EQ(load_error("e.toml", "# only a comment\n\n"),
            "e.toml:1:1: error: the scene file is empty; expected a TOML scene with at least one [[light]]\n"
            "# only a comment\n"
            "^");
  EXPECT_EQ(load_error("dark.toml", "[camera]\nvfov = 30\n[[object]]\nshape = \"box\"\n"),
            "dark.toml:5:1: error: the scene has no [[light]]; expected at least one [[light]] table (without a light "
            "every pixel is the background)\n"
            "\n"
            "^");
  EXPECT_EQ(load_error("e.json", ""),
            "e.json:1:1: error: the scene file is empty; expected a TOML scene with at least one [[light]] (e.json is "
            "not named .toml; haze reads TOML scene files)\n"
            "\n"
            "^");
  EXPECT_EQ(load_error("s.json", "{\"camera\": {\"vfov\": 30}}\n"),
            "s.json:1:1: error: not a TOML file (invalid TOML: Error while parsing root table: expected keys, "
            "tables, whitespace or comments, saw '{'); expected a TOML scene file "
            "(the README's \"Scene files\")\n"
            "{\"camera\": {\"vfov\": 30}}\n"
            "^");
  // A .toml file with a syntax error keeps its message; parse_scene accepts a lightless scene.
  EXPECT_EQ(load_error("bad.toml", "[[light]\n").substr(0, 30), "bad.toml:1:9: error: invalid T");
  EXPECT_EQ(load_error("ok.toml", "[[light]]\n"), "");
  EXPECT_EQ(error_of(""), "");
}

TEST(SceneErrors, MissingFile) {
  try {
    haze::renderer::load_scene("/nonexistent/x.toml");
    FAIL();
  } catch (const SceneError& e) {
    EXPECT_EQ(std::string(e.what()), "/nonexistent/x.toml: error: cannot open the scene file");
  }
}

}  // namespace
