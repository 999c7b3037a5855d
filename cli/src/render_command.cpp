// haze render: renders a scene file to EXR (all channels) and/or PNG/JPEG previews.
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <csignal>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "command.hpp"
#include "haze/methods/registry.hpp"
#include "haze/renderer/image_io.hpp"
#include "haze/renderer/partial.hpp"
#include "haze/images/plugin.hpp"
#include "haze/renderer/render.hpp"

namespace {

namespace hr = haze::renderer;

struct Options {
  std::string scene;
  std::vector<std::string> outputs;
  std::string method = "closed-form";
  double tolerance = 0;  // --tolerance; 0: none given
  std::string shadows{haze::shadows::default_shadow_method};
  int spp = 1;
  std::uint64_t seed = 0;
  int threads = 0;
  std::string crop;
  bool quiet = false;
  double exposure = 0;
  std::string resume;
};

// SIGINT/SIGTERM: the first one asks the render to stop (workers leave their tile at the next
// pixel row) and restores the default action, so a second one ends the process at once (the
// images are still never truncated: they are written to a temporary file and renamed).
std::atomic<bool> g_cancel{false};
volatile std::sig_atomic_t g_signal = 0;
static_assert(std::atomic<bool>::is_always_lock_free, "the signal handler needs a lock-free flag");

extern "C" void on_signal(int sig) {
  g_signal = sig;
  g_cancel.store(true, std::memory_order_relaxed);
}

void install_signal_handlers() {
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESETHAND;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

// "x0,x1,y0,y1" → Crop; false if malformed.
bool parse_crop(const std::string& text, hr::Crop& crop) {
  std::istringstream in(text);
  int v[4];
  char sep;
  for (int i = 0; i < 4; ++i) {
    if (!(in >> v[i])) return false;
    if (i < 3 && (!(in >> sep) || sep != ',')) return false;
  }
  if (in >> sep) return false;
  crop = {v[0], v[1], v[2], v[3]};
  return true;
}

std::string seconds_text(double s) {
  char buf[32];
  if (s < 60) std::snprintf(buf, sizeof buf, "%.1fs", s);
  else std::snprintf(buf, sizeof buf, "%dm%02ds", static_cast<int>(s / 60), static_cast<int>(s) % 60);
  return buf;
}

// A progress bar with elapsed and remaining time, redrawn at most ten times a second.
class ProgressBar {
 public:
  ProgressBar() : m_start(std::chrono::steady_clock::now()) {}
  void update(int done, int total) {
    const auto now = std::chrono::steady_clock::now();
    if (done < total && now - m_last < std::chrono::milliseconds(100)) return;
    m_last = now;
    const double elapsed = std::chrono::duration<double>(now - m_start).count();
    const double f = static_cast<double>(done) / total;
    const int width = 40, filled = static_cast<int>(f * width);
    std::string bar(filled, '=');
    bar.resize(width, ' ');
    const double left = f > 0 ? elapsed * (1 - f) / f : 0;
    std::fprintf(stderr, "\r[%s] %3d%% %s elapsed, %s left ", bar.c_str(), static_cast<int>(100 * f),
                 seconds_text(elapsed).c_str(), seconds_text(left).c_str());
    if (done == total) std::fprintf(stderr, "\n");
    std::fflush(stderr);
  }

 private:
  std::chrono::steady_clock::time_point m_start, m_last{};
};

int run(Options o) {
  if (o.tolerance != 0) {
    // The method at that mixed error (graded:TOL, gk:TOL, auto:TOL; the renderer's closed form
    // stays at full precision): the EXR's haze:method then names the tolerance it ran at.
    if (o.method == "mc") {
      std::fprintf(stderr, "haze render: error: --tolerance: the Monte Carlo reference takes no tolerance "
                           "(its error is its standard error: raise --spp)\n");
      return haze::cli::exit_usage;
    }
    try {
      // The renderer's closed form is the batched one at full precision (it meets any
      // tolerance the option accepts); a closed-form:TOL would lose the batching.
      const std::string named = haze::methods::with_tolerance(o.method, o.tolerance);
      if (o.method != "closed-form") o.method = named;
    } catch (const std::invalid_argument& e) {
      std::fprintf(stderr, "haze render: error: --tolerance: %s\n", e.what());
      return haze::cli::exit_usage;
    }
  }
  hr::RenderOptions opt;
  opt.method = o.method;
  opt.shadows = o.shadows;
  opt.spp = o.spp;
  opt.seed = o.seed;
  opt.threads = o.threads;
  if (!o.crop.empty()) {
    if (!parse_crop(o.crop, opt.crop)) {
      std::fprintf(stderr, "haze render: error: --crop '%s': expected x0,x1,y0,y1 (four integers, pixels)\n",
                   o.crop.c_str());
      return haze::cli::exit_usage;
    }
    opt.has_crop = true;
  }
  for (const auto& out : o.outputs) {
    std::string ext = std::filesystem::path(out).extension().string();
    for (auto& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    if (ext != ".exr" && ext != ".png" && ext != ".jpg" && ext != ".jpeg") {
      std::fprintf(stderr, "haze render: error: -o %s: expected a file ending in .exr, .png, .jpg or .jpeg\n",
                   out.c_str());
      return haze::cli::exit_usage;
    }
  }

  hr::Scene scene;
  try {
    // Load the image module (OpenImageIO, ~0.2 s) in the background while the scene is
    // read and rendered.
    haze::images::preload_images();
    scene = hr::load_scene(o.scene);
    if (!o.quiet)
      for (const auto& note : scene.notes) std::fprintf(stderr, "%s\n", note.c_str());
  } catch (const hr::SceneError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return haze::cli::exit_failure;
  }
  std::unique_ptr<hr::Integrator> integrator;
  try {
    integrator = std::make_unique<hr::Integrator>(scene, o.method, o.shadows);
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "haze render: error: %s\n", e.what());
    return haze::cli::exit_usage;
  }
  std::string key;
  try {
    key = hr::render_key(o.scene, o.method, o.shadows, o.spp, o.seed, scene.inputs);
  } catch (const std::runtime_error& e) {
    std::fprintf(stderr, "haze render: error: %s\n", e.what());
    return haze::cli::exit_failure;
  }
  hr::PartialFrame partial;
  if (!o.resume.empty()) {
    try {
      partial = hr::read_partial(o.resume);
    } catch (const std::runtime_error& e) {
      std::fprintf(stderr, "haze render: error: %s\n", e.what());
      return haze::cli::exit_failure;
    }
    if (const std::string file = hr::resume_key_file_difference(partial.resume_key, key); !file.empty()) {
      std::fprintf(stderr,
                   "haze render: error: cannot resume from %s: %s (a file the scene reads); the result would "
                   "mix two scenes (render again without --resume, or restore the file)\n",
                   o.resume.c_str(), file.c_str());
      return haze::cli::exit_failure;
    }
    if (partial.resume_key != key) {
      std::fprintf(stderr,
                   "haze render: error: cannot resume from %s: it was rendered with '%s', this "
                   "render is '%s' (give the same scene file, --method, --shadows, --spp and --seed)\n",
                   o.resume.c_str(), partial.resume_key.c_str(), key.c_str());
      return haze::cli::exit_failure;
    }
    opt.resume = &partial.frame;
  }
  ProgressBar bar;
  if (!o.quiet && ::isatty(STDERR_FILENO)) opt.progress = [&bar](int d, int t) { bar.update(d, t); };
  opt.cancel = &g_cancel;
  install_signal_handlers();

  hr::Frame frame;
  try {
    frame = hr::render(*integrator, opt);
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "haze render: error: %s\n", e.what());
    return haze::cli::exit_usage;
  }
  hr::RenderMetadata meta;
  meta.scene_file = o.scene;
  meta.method = o.method;
  meta.shadows = integrator->monte_carlo() ? "shadow rays" : integrator->shadow_name();
  meta.spp = o.spp;
  meta.seed = o.seed;
  meta.seconds = frame.seconds;
  meta.version = haze::cli::version_string();
  if (g_cancel.load()) {
    // Interrupted: keep the finished tiles for --resume and exit with 128 + the signal.
    const std::filesystem::path file = hr::partial_path(o.outputs.front());
    const auto done = std::count(frame.tile_done.begin(), frame.tile_done.end(), 1);
    try {
      hr::write_partial(file, frame, meta, key);
    } catch (const std::runtime_error& e) {
      std::fprintf(stderr, "haze render: interrupted; error: %s\n", e.what());
      return 128 + g_signal;
    }
    std::fprintf(stderr,
                 "\nhaze render: interrupted (signal %d): %lld of %zu tiles finished, written to %s; "
                 "continue with the same command and --resume %s\n",
                 static_cast<int>(g_signal), static_cast<long long>(done), frame.tile_done.size(),
                 file.c_str(), file.c_str());
    return 128 + g_signal;
  }
  try {
    for (const auto& out : o.outputs) hr::write_image(out, frame, meta, o.exposure);
  } catch (const std::runtime_error& e) {
    std::fprintf(stderr, "haze render: error: %s\n", e.what());
    return haze::cli::exit_failure;
  }
  // The partial file this command would write is spent once the images are complete.
  if (!o.resume.empty() && std::filesystem::path(o.resume) == hr::partial_path(o.outputs.front())) {
    std::error_code ec;
    std::filesystem::remove(o.resume, ec);
  }
  if (!o.quiet) {
    std::string names;
    for (const auto& out : o.outputs) names += (names.empty() ? "" : ", ") + out;
    std::printf("haze render: %dx%d, %d spp, %s, shadows %s: %.2f s, %.3g camera rays/s -> %s\n",
                frame.window.width(), frame.window.height(), o.spp, o.method.c_str(),
                meta.shadows.c_str(), frame.seconds,
                frame.seconds > 0 ? frame.camera_rays / frame.seconds : 0.0, names.c_str());
  }
  return haze::cli::exit_ok;
}

haze::cli::Registration reg{
    "render", "Render a scene file to EXR (all channels) and PNG/JPEG previews",
    [](CLI::App& sub) -> haze::cli::CommandBody {
      auto o = std::make_shared<Options>();
      sub.add_option("scene", o->scene, "Scene file (TOML, or glTF 2.0: .gltf, .glb)")->required()->check(CLI::ExistingFile);
      sub.add_option("-o,--output", o->outputs,
                     "Output image(s): .exr (float, all channels, metadata) and/or .png/.jpg "
                     "previews; may be repeated")
          ->required()
          ->allow_extra_args(false);
      sub.add_option("--method", o->method,
                     "Segment integral as in haze airlight (closed-form, graded:TOL, gk:TOL, auto:TOL, paper, gauss:N, "
                     "raymarch:N, raymarch-angle:N, ...) or mc (Monte Carlo reference with shadow rays)")
          ->capture_default_str();
      sub.add_option("--tolerance", o->tolerance,
                     "Requested mixed error of every segment integral, in [1e-14, 0.1], for a method that "
                     "takes one (--method graded, gk or auto; closed-form accepts it and stays at full precision)");
      sub.add_option("--shadows", o->shadows,
                     "Volumetric shadows: exact (shadow volumes: exact lit intervals), sampled:N (N shadow "
                     "rays per ray and light, refined by bisection) or none")
          ->capture_default_str();
      sub.add_option("--spp", o->spp,
                     "Camera rays per pixel: an m x m grid for N = m*m, a rank-1 lattice otherwise (jittered for mc)")
          ->check(CLI::Range(1, 1 << 20))
          ->capture_default_str();
      sub.add_option("--seed", o->seed, "Monte Carlo seed (mc)")->capture_default_str();
      sub.add_option("--threads", o->threads, "Worker threads (0: all cores)")
          ->check(CLI::Range(0, 4096))
          ->capture_default_str();
      sub.add_option("--crop", o->crop,
                     "Render only the pixel window [x0, x1) x [y0, y1) of the full frame, "
                     "with exactly its pixel values");
      sub.add_option("--exposure", o->exposure, "Preview exposure in stops (PNG/JPEG)")
          ->capture_default_str();
      sub.add_flag("-q,--quiet", o->quiet, "No progress bar and no summary line");
      sub.add_option("--resume", o->resume,
                     "Continue an interrupted render from its OUT.partial.exr (written on SIGINT "
                     "or SIGTERM); the other options must be those of the interrupted render")
          ->check(CLI::ExistingFile);
      return [o] { return run(*o); };
    }};

}  // namespace
