// haze bench render: render times of the paper's scenes with exact shadows, against ray
// marching at the step count that matches the closed form, in the same run.
//
//   haze bench render [SCENE.toml ...] [--scale S] [--threads T] [--target E] [--max-steps N]
//
// Per scene: the closed-form render with exact shadows (the reference image), the same with
// no shadows, then `raymarch:N` (midpoint rule on each lit interval, same exact shadows) for
// N = 4, 8, 16, ... until its Fig.-5 image error against the closed form (mean over pixels
// of |ΔL| / mean intensity) is below --target (default 1e-4) or N passes --max-steps. Prints
// the wall times and the ratio raymarch/closed-form at the first N that meets the target.
// Then the graded quadrature (methods/quadrature.hpp) at requested tolerances 1e-2, 1e-3, ...
// down to 1e-12, coarsest first, until its image error meets the same target: its time and
// the ratio graded/closed-form (below 1 where the quadrature renders faster).
// --scale renders at a fraction of the scenes' resolution (768×768 for the paper scenes).
// --search-scale S runs the search for N at that (smaller) scale, then renders raymarch:N at
// --scale and measures its error there, doubling N at --scale until the target is met: the
// full-size comparison costs one or two ray-marched renders per scene instead of the whole
// search.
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

struct Options {
  std::vector<std::string> scenes = {"scenes/alley_thick.toml", "scenes/underwater.toml",
                                     "scenes/stage.toml"};
  double scale = 1;
  int threads = 0;
  double target = 1e-4;
  int max_steps = 4096;
  double search_scale = 0;  // 0: search at --scale itself
};

hr::Scene scaled(const hr::Scene& base, double scale) {
  hr::Scene scene = base;
  scene.camera.width = std::max(1, static_cast<int>(std::lround(base.camera.width * scale)));
  scene.camera.height = std::max(1, static_cast<int>(std::lround(base.camera.height * scale)));
  return scene;
}

// Fig.-5 mean error of a against b over R, G, B.
double image_error(const hr::Frame& a, const hr::Frame& b) {
  const std::size_t pixels = static_cast<std::size_t>(b.window.width()) * b.window.height();
  const std::size_t na = a.channels.size(), nb = b.channels.size();
  double mean_b = 0, err = 0;
  for (std::size_t p = 0; p < pixels; ++p)
    for (int c = 0; c < 3; ++c) {
      mean_b += b.pixels[p * nb + c] / 3.0;
      err += std::abs(a.pixels[p * na + c] - b.pixels[p * nb + c]) / 3.0;
    }
  return mean_b > 0 ? err / mean_b : err;
}

// The smallest N = 4, 8, ... up to max_steps whose raymarch:N image is within target of the
// closed form `ref` (the last N tried when none is); its frame and error into f, e.
int search_steps(const hr::Scene& scene, const hr::RenderOptions& opt, const hr::Frame& ref,
                 int first, const Options& o, hr::Frame& f, double& e) {
  for (int n = first;; n *= 2) {
    hr::RenderOptions rm = opt;
    rm.method = "raymarch:" + std::to_string(n);
    f = hr::render(scene, rm);
    e = image_error(f, ref);
    if (e < o.target || 2 * n > o.max_steps) return n;
  }
}

// The coarsest graded:TOL (1e-2, 1e-3, ..., 1e-12) whose image is within target of `ref`.
std::string search_graded(const hr::Scene& scene, const hr::RenderOptions& opt, const hr::Frame& ref,
                          const Options& o, hr::Frame& f, double& e) {
  std::string method;
  for (int k = 2; k <= 12; ++k) {
    hr::RenderOptions g = opt;
    method = g.method = "graded:1e-" + std::to_string(k);
    f = hr::render(scene, g);
    e = image_error(f, ref);
    if (e < o.target) break;
  }
  return method;
}

int run(const Options& o) {
  std::printf("%-12s %9s %12s %12s %14s %10s %12s %8s %14s %10s %12s %8s\n", "scene", "size", "closed-form",
              "no shadows", "raymarch:N", "time", "image error", "ratio", "graded:TOL", "time", "image error",
              "ratio");
  for (const std::string& path : o.scenes) {
    const hr::Scene base = hr::load_scene(path);
    const hr::Scene scene = scaled(base, o.scale);
    const std::string name = std::filesystem::path(path).stem().string();
    hr::RenderOptions opt;
    opt.threads = o.threads;
    opt.shadows = "exact";
    int first = 4;
    std::string searched;
    if (o.search_scale > 0 && o.search_scale != o.scale) {
      // Find N on a small image first; the full-size search starts there.
      const hr::Scene small = scaled(base, o.search_scale);
      const hr::Frame small_ref = hr::render(small, opt);
      hr::Frame f;
      double e = 0;
      first = search_steps(small, opt, small_ref, 4, o, f, e);
      searched = " (N from a " + std::to_string(small.camera.width) + "x" +
                 std::to_string(small.camera.height) + " search)";
    }
    const hr::Frame ref = hr::render(scene, opt);
    hr::RenderOptions none = opt;
    none.shadows = "none";
    const hr::Frame unshadowed = hr::render(scene, none);
    const std::string size = std::to_string(scene.camera.width) + "x" + std::to_string(scene.camera.height);
    hr::Frame f;
    double e = 0;
    int n = search_steps(scene, opt, ref, first, o, f, e);
    bool met = e < o.target;
    // N from the small search met the target at once: check that half of it does not.
    while (met && n == first && n > 4) {
      hr::RenderOptions rm = opt;
      rm.method = "raymarch:" + std::to_string(n / 2);
      hr::Frame half = hr::render(scene, rm);
      const double eh = image_error(half, ref);
      if (!(eh < o.target)) break;
      n /= 2;
      first = n;
      f = std::move(half);
      e = eh;
    }
    const std::string method = "raymarch:" + std::to_string(n);
    hr::Frame fg;
    double eg = 0;
    const std::string graded = search_graded(scene, opt, ref, o, fg, eg);
    std::printf("%-12s %9s %10.2f s %10.2f s %14s %8.2f s %12.2e %7.1fx %14s %8.2f s %12.2e %7.2fx%s%s%s\n",
                name.c_str(), size.c_str(), ref.seconds, unshadowed.seconds, method.c_str(), f.seconds, e,
                f.seconds / ref.seconds, graded.c_str(), fg.seconds, eg, fg.seconds / ref.seconds,
                met ? "" : " (raymarch: target not met)", eg < o.target ? "" : " (graded: target not met)",
                searched.c_str());
    std::fflush(stdout);
  }
  return haze::cli::exit_ok;
}

haze::cli::NestedRegistration reg{
    "bench", "render",
    "Render times of the paper scenes (exact shadows) against ray marching and the graded quadrature at matched image error",
    [](CLI::App& sub) -> haze::cli::CommandBody {
      auto o = std::make_shared<Options>();
      sub.add_option("scenes", o->scenes, "scene files (default: alley_thick, underwater, stage)");
      sub.add_option("--scale", o->scale, "fraction of each scene's resolution (default 1)")
          ->check(CLI::Range(0.01, 4.0));
      sub.add_option("--threads", o->threads, "worker threads (default all cores)")->check(CLI::NonNegativeNumber);
      sub.add_option("--target", o->target, "image error raymarch must reach (default 1e-4)")
          ->check(CLI::PositiveNumber);
      sub.add_option("--max-steps", o->max_steps, "largest N tried (default 4096)")->check(CLI::Range(4, 1 << 20));
      sub.add_option("--search-scale", o->search_scale,
                     "search N at this scale first, then confirm (and raise) it at --scale")
          ->check(CLI::Range(0.01, 4.0));
      return [o] { return run(*o); };
    }};

}  // namespace
