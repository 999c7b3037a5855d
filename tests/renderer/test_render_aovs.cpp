// The EXR that `haze render` writes (the binary, via HAZE_BINARY), read back with read_image:
//  - its channel list, exactly, for an analytic method with two lights and for mc;
//  - the per-light shadow AOVs lit_fraction.L<i> and shadow_boundaries.L<i>, and Z, against a
//    shadow computed by hand: a square occluder under two point lights casts a pyramidal
//    shadow (apex at the light, y < 3, the central projection of the point onto the square
//    inside it: five half-spaces, each linear along a ray), so each camera ray's shadowed
//    piece is a slab clip (Cyrus-Beck) of [0, t_s], t_s from the ray-ground intersection.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include "haze/base/vec3.hpp"
#include "haze/renderer/image_io.hpp"
#include "../support/haze_process.hpp"

namespace {

using namespace haze::renderer;
using haze::Vec3;
namespace fs = std::filesystem;

using haze::test::fresh_dir;

// Runs `haze ARGS` and returns its exit code; stdout and stderr into *out.
int run(const std::string& args, std::string* out) {
  const haze::test::RunResult r = haze::test::run_haze(args);
  *out += r.out;
  return r.status;
}

// Camera (eye, look_at, up = +y, vfov), the occluder (the square |x|, |z| ≤ 1 at y = 3) and
// the ground (y = 0, |x|, |z| ≤ 30) of the scene below; two isotropic lights above them.
const Vec3 eye{0, 2.5, 7}, look_at{0, 0, 1};
constexpr double vfov = 30, occluder_y = 3, occluder_half = 1;
constexpr int width = 24, height = 16;
const Vec3 lights[2] = {{0, 5, 0}, {1.5, 4.5, -1}};

const char* scene_text = R"([camera]
position = [0, 2.5, 7]
look_at = [0, 0, 1]
vfov = 30
resolution = [24, 16]
[medium]
sigma_s = 0.05
[[light]]
position = [0, 5, 0]
intensity = 10
[[light]]
position = [1.5, 4.5, -1]
intensity = [4, 5, 6]
[[object]]
shape = "plane"
size = 60
[[object]]
shape = "plane"
size = [2, 2]
translate = [0, 3, 0]
)";

// The pinhole camera ray through pixel centre (x + 0.5, y + 0.5): image plane at distance 1
// along the view direction, half height tan(vfov/2), square pixels, y down.
Vec3 camera_dir(int x, int y) {
  using haze::cross;
  using haze::normalized;
  const Vec3 f = normalized(look_at - eye);
  const Vec3 r = normalized(cross(f, Vec3{0, 1, 0}));
  const Vec3 u = cross(r, f);
  const double t = std::tan(vfov / 2 * std::numbers::pi / 180);
  const double sx = (2 * (x + 0.5) / width - 1) * t * width / height;
  const double sy = (1 - 2 * (y + 0.5) / height) * t;
  return normalized(f + sx * r + sy * u);
}

// The shadowed piece [t0, t1] of the ray eye + t·dir for light l (t0 ≥ t1 when none): the
// points p with p_y < occluder_y whose projection from the light onto y = occluder_y,
// q = L + (L_y - occluder_y)/(L_y - p_y) · (p - L), has |q_x|, |q_z| ≤ occluder_half. Times
// (L_y - p_y) > 0 each condition is linear in p: a + b·t ≤ 0 along the ray.
struct Piece {
  double t0, t1;
};
Piece shadow_piece(Vec3 dir, Vec3 light, double t_max) {
  double t0 = 0, t1 = t_max;
  auto clip = [&](double a, double b) {  // keep a + b t ≤ 0
    if (b == 0) {
      if (a > 0) t1 = -1;
      return;
    }
    const double t = -a / b;
    if (b > 0) t1 = std::min(t1, t);
    else t0 = std::max(t0, t);
  };
  const double hy = light.y - occluder_y;
  clip(eye.y - occluder_y, dir.y);  // p_y - occluder_y ≤ 0
  // w = L_y - p_y; q_x - L_x = hy (p_x - L_x) / w, so |L_x w + hy (p_x - L_x)| ≤ half · w.
  for (int axis : {0, 2}) {
    const double lc = axis == 0 ? light.x : light.z;
    const double ec = axis == 0 ? eye.x : eye.z, dc = axis == 0 ? dir.x : dir.z;
    const double wa = light.y - eye.y, wb = -dir.y;                          // w = wa + wb t
    const double ga = lc * wa + hy * (ec - lc), gb = lc * wb + hy * dc;      // g = ga + gb t
    clip(ga - occluder_half * wa, gb - occluder_half * wb);                  //  g ≤ half·w
    clip(-ga - occluder_half * wa, -gb - occluder_half * wb);                // -g ≤ half·w
  }
  return {t0, t1};
}

TEST(RenderAovs, ExrChannelsAreExactlyTheDocumentedList) {
  const fs::path d = fresh_dir("haze_test_render_aovs_channels");
  std::ofstream(d / "s.toml") << scene_text;
  std::string out;
  ASSERT_EQ(run("render " + (d / "s.toml").string() + " -q -o " + (d / "cf.exr").string(), &out), 0)
      << out;
  ASSERT_EQ(run("render " + (d / "s.toml").string() + " -q --method mc -o " + (d / "mc.exr").string(), &out),
            0)
      << out;
  EXPECT_EQ(out, "");
  const Image cf = read_image(d / "cf.exr"), mc = read_image(d / "mc.exr");
  // OpenEXR stores channels sorted by name and OpenImageIO hands them back in an order of its
  // own (R, G, B, Z first): the names are compared sorted, so nothing missing, extra or twice.
  auto sorted = [](std::vector<std::string> v) {
    std::sort(v.begin(), v.end());
    return v;
  };
  EXPECT_EQ(sorted(cf.channels), (std::vector<std::string>{"B", "G", "R", "Z", "lit_fraction.L0", "lit_fraction.L1",
                                                           "lit_intervals", "medium.B", "medium.G", "medium.R",
                                                           "shadow_boundaries.L0", "shadow_boundaries.L1",
                                                           "surface.B", "surface.G", "surface.R"}));
  // mc: the standard errors instead of the per-light shadow AOVs.
  EXPECT_EQ(sorted(mc.channels), (std::vector<std::string>{"B", "G", "R", "Z", "lit_intervals", "medium.B",
                                                           "medium.G", "medium.R", "stderr.B", "stderr.G",
                                                           "stderr.R", "surface.B", "surface.G", "surface.R"}));
  EXPECT_EQ(cf.attribute("haze:shadows"), "exact");
  EXPECT_EQ(mc.attribute("haze:method"), "mc");
  fs::remove_all(d);
}

TEST(RenderAovs, LitFractionAndBoundariesMatchAnAnalyticShadow) {
  const fs::path d = fresh_dir("haze_test_render_aovs_shadow");
  std::ofstream(d / "s.toml") << scene_text;
  std::string out;
  ASSERT_EQ(run("render " + (d / "s.toml").string() + " -q -o " + (d / "a.exr").string(), &out), 0) << out;
  const Image img = read_image(d / "a.exr");
  ASSERT_EQ(img.width, width);
  ASSERT_EQ(img.height, height);
  const int z = img.channel("Z");
  const int lit[2] = {img.channel("lit_fraction.L0"), img.channel("lit_fraction.L1")};
  const int bounds[2] = {img.channel("shadow_boundaries.L0"), img.channel("shadow_boundaries.L1")};
  ASSERT_GE(std::min({z, lit[0], lit[1], bounds[0], bounds[1]}), 0);
  int counted[2][3] = {}, near_edge = 0;
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      const Vec3 dir = camera_dir(x, y);
      ASSERT_LT(dir.y, 0);  // every ray goes down to the ground, below the occluder
      const double t_s = -eye.y / dir.y;
      ASSERT_LT(std::max(std::abs(eye.x + t_s * dir.x), std::abs(eye.z + t_s * dir.z)), 30);
      EXPECT_NEAR(img.at(x, y, z), t_s, 2e-6 * t_s) << x << "," << y;
      for (int l = 0; l < 2; ++l) {
        const Piece raw = shadow_piece(dir, lights[l], std::numeric_limits<double>::infinity());
        const Piece s{raw.t0, std::min(raw.t1, t_s)};
        const double shadowed = std::max(0.0, s.t1 - s.t0);
        const double fraction = 1 - shadowed / t_s;
        EXPECT_NEAR(img.at(x, y, lit[l]), fraction, 1e-6) << "light " << l << " pixel " << x << "," << y;
        // Boundaries: the ends of the shadowed piece strictly inside (0, t_s), unless the ray
        // grazes the pyramid or the shadow starts or ends within rounding of the ground.
        const double margin = 1e-6 * t_s;
        if ((raw.t1 > raw.t0 && raw.t1 - raw.t0 < margin) || std::abs(raw.t0 - t_s) < margin ||
            std::abs(raw.t1 - t_s) < margin) {
          ++near_edge;
          continue;
        }
        const int expected = shadowed > 0 ? (s.t0 > 0) + (s.t1 < t_s) : 0;
        EXPECT_EQ(img.at(x, y, bounds[l]), expected) << "light " << l << " pixel " << x << "," << y;
        ++counted[l][expected];
      }
    }
  // Every kind of ray is there for both lights: unshadowed, ending in the shadow, crossing it.
  for (int l = 0; l < 2; ++l)
    for (int k = 0; k < 3; ++k) EXPECT_GE(counted[l][k], 8) << "light " << l << ", " << k << " boundaries";
  EXPECT_LE(near_edge, 4);
  fs::remove_all(d);
}

}  // namespace
