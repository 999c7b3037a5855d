// haze study shadows: exact shadow volumes against sampled:N on the paper's scenes.
//
//   haze study shadows [SCENE.toml ...] [--grid G] [--samples N,...] [--csv OUT.csv]
//                      [--target E]
//
// On a G×G grid of pixel centres of each scene (default 48×48) and for every light, the lit
// intervals of `exact` are the reference. Each `sampled:N` (N from --samples, default 4 to
// 1024) is scored by
//   - the lit-length error: the measure of the symmetric difference of its lit set and the
//     exact one, relative to the segment [0, t_s] (in the angle seen from the light when the
//     ray escapes, as the lit_fraction AOV), mean and worst over rays and lights;
//   - the pixel radiance error: the Fig.-5 image error of the closed-form medium radiance
//     computed on its intervals against the one on the exact intervals (mean |ΔL| over rays
//     and channels divided by the mean exact radiance, and the worst ray);
//   - its cost: nanoseconds per (ray, light) of the shadow query alone, timed in the same run
//     as exact's on one thread.
// The summary gives, per scene, the smallest N whose worst lit-length error is within
// --target (default 1e-6 of the segment) and its cost relative to exact. The CSV is the
// source of truth for tools/plot_shadow_study.py.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "command.hpp"
#include "haze/renderer/render.hpp"

namespace {

namespace hr = haze::renderer;
namespace al = haze::airlight;
using haze::shadows::Interval;

struct Options {
  std::vector<std::string> scenes = {"scenes/stage.toml", "scenes/alley_thick.toml",
                                     "scenes/underwater.toml", "scenes/fence.toml",
                                     "scenes/window_shafts.toml"};
  int grid = 48;
  std::vector<int> samples = {4, 8, 16, 32, 64, 128, 256, 512, 1024};
  std::string csv;
  double target = 1e-6;
};

// Measure of the symmetric difference of two sorted, disjoint interval lists.
double symmetric_difference(const std::vector<Interval>& a, const std::vector<Interval>& b,
                            const haze::shadows::SegmentMeasure& m) {
  double both = 0;
  std::size_t i = 0, j = 0;
  while (i < a.size() && j < b.size()) {
    const double lo = std::max(a[i].t0, b[j].t0), hi = std::min(a[i].t1, b[j].t1);
    if (hi > lo) both += m(hi) - m(lo);
    (a[i].t1 < b[j].t1 ? i : j)++;
  }
  return std::max(0.0, m.of(a) + m.of(b) - 2 * both);
}

struct Row {
  std::string method;
  int n = 0;  // 0 for exact
  double ns = 0, mean_len = 0, max_len = 0, image_mean = 0, image_max = 0, boundaries = 0;
  int over_target = 0;
};

int run(const Options& o) {
  std::FILE* csv = nullptr;
  if (!o.csv.empty()) {
    csv = std::fopen(o.csv.c_str(), "w");
    if (!csv) {
      std::fprintf(stderr, "haze study shadows: cannot write %s\n", o.csv.c_str());
      return haze::cli::exit_failure;
    }
    std::fprintf(csv, "scene,method,N,queries,ns_per_query,mean_lit_length_error,max_lit_length_error,"
                      "queries_over_target,image_error_mean,image_error_max_ray,boundaries_per_query\n");
  }
  std::printf("%-14s %-14s %8s %12s %12s %8s %12s %12s %8s\n", "scene", "method", "ns/query",
              "mean lit err", "max lit err", "> target", "image err", "worst ray", "bounds");
  for (const std::string& path : o.scenes) {
    const hr::Scene scene = hr::load_scene(path);
    const std::string name = std::filesystem::path(path).stem().string();
    const hr::Integrator exact_integrator(scene, "closed-form", "exact");
    const auto& rays_scene = exact_integrator.ray_scene();
    // The grid of camera rays and their surfaces.
    std::vector<haze::shadows::Ray> rays;
    std::vector<double> t_s;
    for (int gy = 0; gy < o.grid; ++gy)
      for (int gx = 0; gx < o.grid; ++gx) {
        rays.push_back(exact_integrator.camera_ray((gx + 0.5) * scene.camera.width / o.grid,
                                                   (gy + 0.5) * scene.camera.height / o.grid));
        t_s.push_back(rays_scene.intersect(rays.back()).t);
      }
    const std::size_t lights = scene.lights.size();
    const std::size_t queries = rays.size() * lights;
    // Medium radiance (sum of channels) of each ray with a given shadow method.
    // Returns the time of the traces (ns per camera ray).
    auto radiance = [&](const std::string& shadows, std::vector<double>& out) {
      const hr::Integrator integ(scene, "closed-form", shadows);
      hr::TraceState state = integ.make_state();
      out.resize(rays.size());
      const auto start = std::chrono::steady_clock::now();
      for (std::size_t r = 0; r < rays.size(); ++r) {
        const hr::Rgb m = integ.trace(rays[r], state).medium;
        out[r] = m[0] + m[1] + m[2];
      }
      return std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - start).count() /
             static_cast<double>(rays.size());
    };
    // Lit intervals of every (ray, light) and the time per query.
    std::vector<haze::Vec3> positions;
    for (const auto& l : scene.lights) positions.push_back(l.position);
    const std::vector<haze::shadows::TriangleMesh> meshes = hr::scene_meshes(scene);
    auto intervals = [&](const std::string& method, std::vector<std::vector<Interval>>& out) {
      const auto shadow = haze::shadows::make_shadow_method(method, rays_scene, meshes, positions);
      out.assign(queries, {});
      std::vector<Interval> scratch;
      for (std::size_t r = 0; r < rays.size(); ++r)
        for (std::size_t l = 0; l < lights; ++l) {
          shadow->lit_intervals(rays[r], positions[l], t_s[r], scratch);
          out[r * lights + l] = scratch;
        }
      // Timed passes until 0.2 s have elapsed (at least one).
      double total = 0, boundaries = 0;
      int passes = 0;
      const auto start = std::chrono::steady_clock::now();
      do {
        for (std::size_t r = 0; r < rays.size(); ++r)
          for (std::size_t l = 0; l < lights; ++l) {
            shadow->lit_intervals(rays[r], positions[l], t_s[r], scratch);
            boundaries += static_cast<double>(scratch.size());
          }
        ++passes;
        total = std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - start).count();
      } while (total < 2e8);
      if (boundaries < 0) std::printf("\n");  // keeps the timed calls live
      return total / (static_cast<double>(queries) * passes);
    };
    std::vector<std::vector<Interval>> ref;
    Row exact_row{"exact", 0};
    exact_row.ns = intervals("exact", ref);
    std::vector<double> ref_radiance, unshadowed;
    // The whole trace (closed form, surface term) with exact shadows against none, twice
    // each, alternating, keeping the faster of each.
    double trace_none = 1e300, trace_exact = 1e300;
    for (int k = 0; k < 2; ++k) {
      trace_none = std::min(trace_none, radiance("none", unshadowed));
      trace_exact = std::min(trace_exact, radiance("exact", ref_radiance));
    }
    double mean_radiance = 0;
    for (double v : ref_radiance) mean_radiance += v / static_cast<double>(rays.size());
    auto count_boundaries = [&](const std::vector<std::vector<Interval>>& iv) {
      double b = 0;
      for (std::size_t q = 0; q < queries; ++q) b += haze::shadows::boundary_count(iv[q], t_s[q / lights]);
      return b / static_cast<double>(queries);
    };
    exact_row.boundaries = count_boundaries(ref);
    std::vector<Row> rows = {exact_row};
    for (int n : o.samples) {
      Row row{"sampled", n};
      std::vector<std::vector<Interval>> got;
      row.ns = intervals("sampled:" + std::to_string(n), got);
      for (std::size_t q = 0; q < queries; ++q) {
        const std::size_t r = q / lights;
        const haze::shadows::SegmentMeasure m(rays[r].origin, rays[r].dir, positions[q % lights], t_s[r]);
        const double e = symmetric_difference(got[q], ref[q], m);
        row.mean_len += e / static_cast<double>(queries);
        row.max_len = std::max(row.max_len, e);
        row.over_target += e > o.target;
      }
      row.boundaries = count_boundaries(got);
      std::vector<double> rad;
      radiance("sampled:" + std::to_string(n), rad);
      for (std::size_t r = 0; r < rays.size(); ++r) {
        const double e = std::abs(rad[r] - ref_radiance[r]) / (mean_radiance > 0 ? mean_radiance : 1);
        row.image_mean += e / static_cast<double>(rays.size());
        row.image_max = std::max(row.image_max, e);
      }
      rows.push_back(row);
    }
    const Row* match = nullptr;
    for (const Row& row : rows) {
      const std::string label = row.n ? row.method + ":" + std::to_string(row.n) : row.method;
      std::printf("%-14s %-14s %8.0f %12.2e %12.2e %8d %12.2e %12.2e %8.2f\n", name.c_str(),
                  label.c_str(), row.ns, row.mean_len, row.max_len, row.over_target, row.image_mean,
                  row.image_max, row.boundaries);
      if (csv)
        std::fprintf(csv, "%s,%s,%d,%zu,%.1f,%.6e,%.6e,%d,%.6e,%.6e,%.4f\n", name.c_str(),
                     row.method.c_str(), row.n, queries, row.ns, row.mean_len, row.max_len,
                     row.over_target, row.image_mean, row.image_max, row.boundaries);
      if (row.n && !match && row.max_len <= o.target) match = &row;
    }
    std::printf("%-14s trace with exact shadows %.2fx the unshadowed trace (%.0f ns against %.0f ns per camera ray)\n",
                name.c_str(), trace_exact / trace_none, trace_exact, trace_none);
    if (csv)
      std::fprintf(csv, "%s,trace-none,0,%zu,%.1f,,,,,,\n%s,trace-exact,0,%zu,%.1f,,,,,,\n", name.c_str(),
                   rays.size(), trace_none, name.c_str(), rays.size(), trace_exact);
    const Row& last = rows.back();
    if (match)
      std::printf("%-14s sampled:%d is the first within %.0e of the segment everywhere: %.1fx the cost of exact\n\n",
                  name.c_str(), match->n, o.target, match->ns / exact_row.ns);
    else
      std::printf("%-14s no sampled:N up to %d is within %.0e of the segment everywhere "
                  "(%d of %zu queries over); sampled:%d costs %.1fx exact\n\n",
                  name.c_str(), last.n, o.target, last.over_target, queries, last.n, last.ns / exact_row.ns);
    std::fflush(stdout);
  }
  if (csv) std::fclose(csv);
  return haze::cli::exit_ok;
}

haze::cli::NestedRegistration reg{
    "study", "shadows",
    "Exact shadow volumes against sampled:N on the paper's scenes: lit-length and pixel error "
    "against cost",
    [](CLI::App& sub) -> haze::cli::CommandBody {
      auto o = std::make_shared<Options>();
      sub.add_option("scenes", o->scenes, "scene files (default: the paper's scenes, fence, window_shafts)");
      sub.add_option("--grid", o->grid, "G: a G×G grid of pixel centres per scene (default 48)")
          ->check(CLI::Range(1, 4096));
      sub.add_option("--samples", o->samples, "N of sampled:N to compare (default 4,...,1024)")
          ->delimiter(',')
          ->check(CLI::Range(2, 1000000));
      sub.add_option("--csv", o->csv, "write one line per scene and method");
      sub.add_option("--target", o->target,
                     "lit-length error (fraction of the segment) that counts as matching exact (default 1e-6)")
          ->check(CLI::PositiveNumber);
      return [o] { return run(*o); };
    }};

}  // namespace
