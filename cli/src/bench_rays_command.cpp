// haze bench rays: Embree single rays against 16-wide packets, for the three kinds of rays
// haze traces, on a scene's camera rays (measured, so the renderer uses packets only where
// they pay).
//
//   haze bench rays [SCENE.toml] [--seconds S]
//
// Primary rays: the camera rays of 4×4 pixel blocks, as single rtcIntersect1 calls and as one
// rtcIntersect16 packet per block. Shadow rays: from each light to the primary hit points of
// the block (occluded1 against occluded16). Shadow-volume queries: exact lit intervals of the
// block's rays, one by one (an enumeration ray each plus the pieces' shadow rays) and as the
// renderer does them (ShadowMethod::lit_intervals_packet: one enumeration packet, the pieces'
// shadow rays in packets across the rays). One thread; each kind
// repeated until --seconds (default 0.5) have elapsed; the two forms are checked to agree.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "command.hpp"
#include "haze/renderer/render.hpp"

namespace {

namespace hr = haze::renderer;
namespace hs = haze::shadows;

struct Options {
  std::string scene = "scenes/stage.toml";
  double seconds = 0.5;
};

template <class F>
double ns_per_ray(F&& pass, std::size_t rays, double seconds) {
  int passes = 0;
  double elapsed = 0;
  const auto start = std::chrono::steady_clock::now();
  do {
    pass();
    ++passes;
    elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  } while (elapsed < seconds);
  return elapsed * 1e9 / (static_cast<double>(passes) * static_cast<double>(rays));
}

int run(const Options& o) {
  const hr::Scene scene = hr::load_scene(o.scene);
  const hr::Integrator integ(scene, "closed-form", "exact");
  const hs::RayScene& rs = integ.ray_scene();
  // Camera rays in 4×4 blocks, block after block.
  std::vector<hs::Ray> rays;
  const int w = scene.camera.width / 4 * 4, h = scene.camera.height / 4 * 4;
  for (int by = 0; by < h; by += 4)
    for (int bx = 0; bx < w; bx += 4)
      for (int k = 0; k < 16; ++k) rays.push_back(integ.camera_ray(bx + k % 4 + 0.5, by + k / 4 + 0.5));
  const std::size_t n = rays.size();
  std::vector<hs::Hit> single(n), packet(n);
  volatile double sink = 0;
  const double t1 = ns_per_ray([&] { for (std::size_t i = 0; i < n; ++i) single[i] = rs.intersect(rays[i]); }, n, o.seconds);
  const double t16 = ns_per_ray([&] { for (std::size_t i = 0; i < n; i += 16) rs.intersect_packet(&rays[i], 16, &packet[i]); }, n, o.seconds);
  std::size_t disagree = 0;
  for (std::size_t i = 0; i < n; ++i) disagree += single[i].object != packet[i].object;
  std::printf("%s: %zu camera rays in 4x4 blocks, %zu triangles, one thread\n", o.scene.c_str(), n, rs.triangle_count());
  std::printf("primary rays      single %7.1f ns/ray   packet of 16 %7.1f ns/ray   packet speed-up %.2fx (%zu disagree)\n",
              t1, t16, t1 / t16, disagree);
  // Shadow rays from each light to the visible points.
  for (std::size_t l = 0; l < scene.lights.size(); ++l) {
    const haze::Vec3 light = scene.lights[l].position;
    std::vector<haze::Vec3> dirs(n);
    std::vector<double> far(n);
    for (std::size_t i = 0; i < n; ++i) {
      const double t = std::isinf(single[i].t) ? 1e3 : single[i].t;
      const haze::Vec3 q = rays[i].origin + t * rays[i].dir - light;
      const double d = haze::length(q);
      dirs[i] = (1.0 / d) * q;
      far[i] = d * (1 - 1e-4);
    }
    std::vector<char> b1(n);
    bool b16[16];
    const double s1 = ns_per_ray([&] { for (std::size_t i = 0; i < n; ++i) b1[i] = rs.occluded({light, dirs[i]}, 0, far[i]); }, n, o.seconds);
    std::size_t mismatch = 0;
    const double s16 = ns_per_ray([&] {
      mismatch = 0;
      for (std::size_t i = 0; i < n; i += 16) {
        rs.occluded_packet(light, &dirs[i], &far[i], 16, b16);
        for (int k = 0; k < 16; ++k) mismatch += b16[k] != static_cast<bool>(b1[i + k]);
      }
    }, n, o.seconds);
    std::printf("shadow rays L%zu    single %7.1f ns/ray   packet of 16 %7.1f ns/ray   packet speed-up %.2fx (%zu disagree)\n",
                l, s1, s16, s1 / s16, mismatch);
  }
  // Exact shadow-volume queries per (ray, light).
  const auto exact = hs::make_shadow_method("exact", rs, hr::scene_meshes(scene), {});
  std::vector<hs::Interval> out;
  for (std::size_t l = 0; l < scene.lights.size(); ++l) {
    const haze::Vec3 light = scene.lights[l].position;
    const double te = ns_per_ray([&] {
      for (std::size_t i = 0; i < n; ++i) {
        exact->lit_intervals(rays[i], light, single[i].t, out);
        sink = sink + static_cast<double>(out.size());
      }
    }, n, o.seconds);
    // The renderer's form: the block's 16 rays at once (one enumeration packet, the pieces'
    // shadow rays in packets across the rays).
    std::vector<std::vector<hs::Interval>> outs(16);
    std::vector<hs::Interval>* out_ptrs[16];
    for (int k = 0; k < 16; ++k) out_ptrs[k] = &outs[k];
    std::vector<double> t_max(n);
    for (std::size_t i = 0; i < n; ++i) t_max[i] = single[i].t;
    const double tp = ns_per_ray([&] {
      for (std::size_t i = 0; i < n; i += 16) {
        exact->lit_intervals_packet(&rays[i], &t_max[i], 16, light, out_ptrs);
        sink = sink + static_cast<double>(outs[0].size());
      }
    }, n, o.seconds);
    std::size_t differ = 0;
    for (std::size_t i = 0; i < n; i += 16) {
      exact->lit_intervals_packet(&rays[i], &t_max[i], 16, light, out_ptrs);
      for (int k = 0; k < 16; ++k) {
        exact->lit_intervals(rays[i + k], light, t_max[i + k], out);
        bool same = out.size() == outs[k].size();
        for (std::size_t j = 0; same && j < out.size(); ++j)
          same = out[j].t0 == outs[k][j].t0 && out[j].t1 == outs[k][j].t1;
        differ += !same;
      }
    }
    std::printf("exact shadows L%zu  single %7.1f ns/query  packet of 16 %7.1f ns/query  packet speed-up %.2fx (%zu differ)\n",
                l, te, tp, te / tp, differ);
  }
  return haze::cli::exit_ok;
}

haze::cli::NestedRegistration reg{
    "bench", "rays", "Embree single rays against 16-wide packets for primary, shadow and shadow-volume rays",
    [](CLI::App& sub) -> haze::cli::CommandBody {
      auto o = std::make_shared<Options>();
      sub.add_option("scene", o->scene, "scene file (default scenes/stage.toml)");
      sub.add_option("--seconds", o->seconds, "time per measurement (default 0.5)")->check(CLI::PositiveNumber);
      return [o] { return run(*o); };
    }};

}  // namespace
