// haze bench: speed of the segment integral (and, as they land, of renders).
//
//   haze bench airlight [--seconds S] [--threads T] [--intervals N]
//
// For each mode of the seed paper's Table 4 (isotropic, linear anisotropic, Rayleigh,
// spotlight cos^4, light ball) plus spotlight cos^10 and a light of order 64, on 1..T threads:
// channel-segments per second of the closed form, scalar (evaluate() per interval and
// channel) and batched (one evaluate_batch() over the N intervals x 3 channels of a ray),
// the speed-up, and the batched rate as frames per second at 768² next to the paper's GTX 280
// figures. Geometry: a fixed pseudo-random set of camera rays, lights and segments.
//
//   haze bench order [--seconds S] [--csv FILE] [--paper]
//
// Cost per segment against total order (see run_bench_order).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <span>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "command.hpp"
#include "haze/airlight/batch.hpp"
#include "haze/airlight/closed_form.hpp"
#include "haze/airlight/cosine_polynomial.hpp"
#include "haze/airlight/method.hpp"
#include "haze/airlight/simd.hpp"
#include "haze/airlight/piecewise.hpp"
#include "haze/methods/registry.hpp"

namespace {

namespace al = haze::airlight;

struct Mode {
  std::string name;
  al::CosinePolynomial phase, light;
  double paper_fps;  // Table 4 (0 where the paper has no entry)
};

struct Sample {
  haze::Vec3 eye, dir, light, axis;
  double t0, t1;
};

// A deterministic generator (splitmix64) so every run measures the same segments.
struct Rng {
  unsigned long long s;
  double uniform() {
    unsigned long long z = (s += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return ((z ^ (z >> 31)) >> 11) * 0x1.0p-53;
  }
  haze::Vec3 unit() {
    const double z = 2 * uniform() - 1, p = 2 * M_PI * uniform(), r = std::sqrt(1 - z * z);
    return {r * std::cos(p), r * std::sin(p), z};
  }
};

std::vector<Sample> make_samples(std::size_t n) {
  Rng rng{12345};
  std::vector<Sample> s(n);
  for (auto& x : s) {
    x.eye = {0, 0, 0};
    x.dir = haze::normalized(haze::Vec3{rng.uniform() - 0.5, rng.uniform() - 0.5, 1.0});
    x.light = {10 * rng.uniform() - 5, 10 * rng.uniform() - 5, 5 + 10 * rng.uniform()};
    x.axis = rng.unit();
    x.t0 = 2 * rng.uniform();
    x.t1 = x.t0 + 1 + 20 * rng.uniform();
  }
  return s;
}

// Scalar against batched: per (ray, light) one prepare(), then `intervals` lit intervals (the
// sample's segment cut in equal pieces) times three colour channels (σt = 0.08, 0.12, 0.18):
// evaluate() per interval and channel, or one evaluate_batch() over all of them. The rate
// counts channel-segments (one interval in one channel) per second, prepare included.
// How the lanes are evaluated: one evaluate() per lane, one evaluate_batch() per (ray, light),
// or one ClosedFormRayBatch over 16 rays (the renderer's 4×4 pixel blocks).
enum class Path { scalar, batched, rays };

double airlight_rate(Path path, const Mode& mode, const std::vector<Sample>& samples,
                     const std::vector<al::RayLightGeometry>& geo, int intervals, double seconds,
                     double& checksum) {
  const bool batched = path == Path::batched;
  al::ClosedFormMethod method;
  al::ClosedFormRayBatch rays;
  const double sigma[3] = {0.08, 0.12, 0.18};
  const std::size_t lanes = 3 * static_cast<std::size_t>(intervals);
  std::vector<double> sig(lanes), t0(lanes), t1(lanes), out(lanes);
  // CPU time of this thread: on a shared machine it counts only the time the thread ran.
  auto cpu_seconds = [] {
    timespec ts;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
  };
  const double start = cpu_seconds();
  std::size_t count = 0;
  double elapsed = 0, sum = 0;
  while (elapsed < seconds && path == Path::rays) {
    for (std::size_t i0 = 0; i0 < samples.size(); i0 += 16) {
      rays.clear();
      for (std::size_t i = i0; i < std::min(samples.size(), i0 + 16); ++i) {
        const int r = rays.add_ray(geo[i], mode.phase, mode.light);
        const double a = samples[i].t0, len = (samples[i].t1 - a) / intervals;
        for (int j = 0; j < intervals; ++j)
          for (int c = 0; c < 3; ++c) rays.add_lane(r, sigma[c], a + j * len, a + (j + 1) * len);
      }
      for (double x : rays.evaluate()) sum += x;
      count += rays.lanes();
    }
    elapsed = cpu_seconds() - start;
  }
  while (elapsed < seconds && path != Path::rays) {
    for (std::size_t i = 0; i < samples.size(); ++i) {
      method.prepare(geo[i], mode.phase, mode.light);
      const double a = samples[i].t0, len = (samples[i].t1 - a) / intervals;
      for (int j = 0; j < intervals; ++j)
        for (int c = 0; c < 3; ++c) {
          sig[3 * j + c] = sigma[c];
          t0[3 * j + c] = a + j * len;
          t1[3 * j + c] = a + (j + 1) * len;
        }
      if (batched) {
        method.evaluate_batch(std::span<const double>(sig), t0, t1, out);
        for (double x : out) sum += x;
      } else {
        for (std::size_t l = 0; l < lanes; ++l) sum += method.evaluate(sig[l], t0[l], t1[l]);
      }
      count += lanes;
    }
    elapsed = cpu_seconds() - start;
  }
  checksum += sum;
  return count / elapsed;
}

// Total rate of `threads` threads running airlight_rate at once (each rate per second of that
// thread's CPU time, so the sum is the throughput of `threads` cores when they are not shared).
double airlight_throughput(Path path, const Mode& mode, const std::vector<Sample>& samples,
                           const std::vector<al::RayLightGeometry>& geo, int intervals,
                           double seconds, int threads, double& checksum) {
  std::vector<double> rate(threads), sums(threads);
  std::vector<std::thread> pool;
  for (int i = 0; i < threads; ++i)
    pool.emplace_back([&, i] { rate[i] = airlight_rate(path, mode, samples, geo, intervals, seconds, sums[i]); });
  for (auto& th : pool) th.join();
  double total = 0;
  for (int i = 0; i < threads; ++i) {
    total += rate[i];
    checksum += sums[i];
  }
  return total;
}

int run_bench_airlight(double seconds, int max_threads, int intervals) {
  const auto iso = al::phase::isotropic();
  const double lin_b[] = {1.0, 0.5};
  std::vector<double> lobe(63);  // a smooth lobe of order 62, times Rayleigh: total order 64
  for (int n = 0; n < 63; ++n) lobe[n] = (2 * n + 1) * std::pow(0.9, n) / 63;
  // The paper's Table 4 (GTX 280, 768², fps; 0 where it has no entry) and a high-order light.
  const std::vector<Mode> modes = {
      {"isotropic", iso, al::distribution::isotropic(), 315},
      {"linear anisotropic", iso, al::distribution::legendre(lin_b), 80.7},
      {"Rayleigh", al::phase::rayleigh(), al::distribution::isotropic(), 44.7},
      {"spot cos^4", iso, al::distribution::spot(4), 3.53},
      {"spot cos^10", iso, al::distribution::spot(10), 0},
      {"light ball", iso, al::distribution::light_ball(), 1.71},
      {"high order (Rayleigh x lobe 62)", al::phase::rayleigh(), al::distribution::legendre(lobe), 0},
  };
  const auto samples = make_samples(2048);
  std::vector<al::RayLightGeometry> geo;
  for (const auto& x : samples) geo.push_back(al::ray_light_geometry(x.eye, x.dir, x.light, x.axis));
  double load = 0;
  if (std::FILE* f = std::fopen("/proc/loadavg", "r")) {
    if (std::fscanf(f, "%lf", &load) != 1) load = 0;
    std::fclose(f);
  }
  std::printf("haze bench airlight: closed-form, %zu rays, %d lit interval(s) x 3 colour channels per "
              "(ray, light) = %d lanes per batch; SIMD target %s (%zu lanes of double); %.2f s per "
              "measurement\n",
              samples.size(), intervals, 3 * intervals, al::simd_target_name(), al::batch_lanes(), seconds);
  std::printf("%-32s %5s %7s %13s %13s %8s %13s %10s %10s %8s\n", "mode", "order", "threads",
              "scalar Mseg/s", "batch Mseg/s", "speed-up", "16 rays Mseg/s", "haze fps", "paper fps", "ratio");
  double checksum = 0;
  for (const auto& mode : modes) {
    for (int threads = 1; threads <= max_threads; ++threads) {
      const double scalar = airlight_throughput(Path::scalar, mode, samples, geo, intervals, seconds, threads, checksum);
      const double batch = airlight_throughput(Path::batched, mode, samples, geo, intervals, seconds, threads, checksum);
      const double block = airlight_throughput(Path::rays, mode, samples, geo, intervals, seconds, threads, checksum);
      // One frame: 768² pixels, one lit segment per pixel in each of 3 channels, at the rate of
      // the renderer's path (lanes of 16 rays per call).
      const double fps = block / (3.0 * 768.0 * 768.0);
      std::printf("%-32s %5d %7d %13.2f %13.2f %8.2f %13.2f %10.2f", mode.name.c_str(),
                  mode.phase.order() + mode.light.order(), threads, scalar * 1e-6, batch * 1e-6,
                  batch / scalar, block * 1e-6, fps);
      if (mode.paper_fps > 0)
        std::printf(" %10.2f %8.2f\n", mode.paper_fps, fps / mode.paper_fps);
      else
        std::printf(" %10s %8s\n", "-", "-");
    }
  }
  std::printf("Mseg/s: million channel-segments (one lit interval in one colour channel) per second of "
              "thread CPU time (summed over threads; load average %.1f at the start), prepare() per (ray, light) "
              "included.\n16 rays: the lanes of 16 rays (of different geometry, one phase and light) in one SIMD call, as the renderer\n"
              "evaluates a 4x4 pixel block. haze fps = 16-ray rate / (3 x 768 x 768); ratio = "
              "haze fps / paper fps (GTX 280, Table 4, each channel computed separately).\n(checksum %.6g)\n",
              load, checksum);
  return haze::cli::exit_ok;
}

// Cost against total order: light Legendre series of order N - 2 with a Rayleigh phase (a
// smooth narrow lobe, b_n = (2n+1) 0.9^n truncated), one prepare per (ray, light) and then
// evaluations of further intervals of the same ray. Also the narrow-spot comparison of the
// high-order issue: ς^64 as a polynomial against a compact cone (ς^n on [cos 10°, 1]).
int run_bench_order(double seconds, const std::string& csv_path, bool with_paper) {
  const auto samples = make_samples(2048);
  std::vector<al::RayLightGeometry> geo;
  for (const auto& s : samples) geo.push_back(al::ray_light_geometry(s.eye, s.dir, s.light, s.axis));
  const auto rayleigh = al::phase::rayleigh();
  std::ofstream csv;
  if (!csv_path.empty()) {
    csv.open(csv_path);
    if (!csv) {
      std::fprintf(stderr, "haze bench order: %s: cannot write the CSV\n", csv_path.c_str());
      return haze::cli::exit_failure;
    }
    csv << "method,total_order,ns_prepare,ns_evaluate,ns_segment,ns_single\n";
  }
  using clock = std::chrono::steady_clock;
  const double sigma_t = 0.12;
  auto measure = [&](auto& method, const auto& phase, const auto& light, double& ns_prep,
                     double& ns_eval, double& ns_single) {
    double sum = 0;
    std::size_t count = 0;
    auto start = clock::now();
    double elapsed = 0;
    while (elapsed < seconds) {
      for (const auto& g : geo) method.prepare(g, phase, light);
      count += geo.size();
      elapsed = std::chrono::duration<double>(clock::now() - start).count();
    }
    ns_prep = 1e9 * elapsed / count;
    count = 0;
    elapsed = 0;
    start = clock::now();
    while (elapsed < seconds) {
      for (std::size_t i = 0; i < geo.size(); i += 64) {
        method.prepare(geo[i], phase, light);
        for (std::size_t j = 0; j < 64 && i + j < samples.size(); ++j)
          sum += method.evaluate(sigma_t, samples[i + j].t0, samples[i + j].t1);
        count += std::min<std::size_t>(64, samples.size() - i);
      }
      elapsed = std::chrono::duration<double>(clock::now() - start).count();
    }
    ns_eval = 1e9 * elapsed / count;  // includes 1/64 of a prepare
    // A ray with one lit interval in one channel: prepare, then that interval only (it pays
    // every per-(ray, light, σt) set-up, such as the Olver solve of its extinction).
    count = 0;
    elapsed = 0;
    start = clock::now();
    while (elapsed < seconds) {
      for (std::size_t i = 0; i < geo.size(); ++i) {
        method.prepare(geo[i], phase, light);
        sum += method.evaluate(sigma_t, samples[i].t0, samples[i].t1);
      }
      count += geo.size();
      elapsed = std::chrono::duration<double>(clock::now() - start).count();
    }
    ns_single = 1e9 * elapsed / count;
    return sum;
  };
  std::printf("haze bench order: ns per segment against total order (Rayleigh phase + light of order N-2)\n");
  std::printf("ns/interval: the mean of 64 intervals of one ray at one extinction after a prepare;\n"
              "ns/segment = ns/prepare + ns/interval; ns/single: a prepare and one interval (a ray\n"
              "with one lit interval per channel pays every per-extinction set-up on it)\n");
  std::printf("%-12s %5s %12s %12s %12s %12s\n", "method", "order", "ns/prepare", "ns/interval", "ns/segment",
              "ns/single");
  double checksum = 0;
  std::vector<std::string> methods{"closed-form"};
  if (with_paper) methods.push_back("paper");
  for (const auto& name : methods) {
    for (int order : {2, 3, 4, 6, 8, 12, 16, 24, 32, 48, 64, 96, 100, 128}) {
      if (name == "paper" && order > 24) break;  // O(N^4) and useless there (see the study)
      std::vector<double> b(order - 1);
      for (int n = 0; n < order - 1; ++n) b[n] = (2 * n + 1) * std::pow(0.9, n) / (order - 1);
      const auto light = al::distribution::legendre(b);
      auto method = haze::methods::make_method(name);
      double prep = 0, eval = 0, single = 0;
      checksum += measure(*method, rayleigh, light, prep, eval, single);
      std::printf("%-12s %5d %12.1f %12.1f %12.1f %12.1f\n", name.c_str(), order, prep, eval, prep + eval, single);
      if (csv)
        csv << name << ',' << order << ',' << prep << ',' << eval << ',' << prep + eval << ',' << single << '\n';
    }
  }
  // Narrow spot: polynomial ς^64 against the compact cone ς^4 on [cos 10°, 1].
  {
    al::PiecewiseMethod method;
    const al::PiecewiseCosine poly = al::distribution::spot(64);
    const al::PiecewiseCosine cone = al::distribution::compact_spot(4, std::cos(10 * M_PI / 180));
    const al::PiecewiseCosine iso = al::phase::isotropic();
    double prep = 0, eval = 0, single = 0;
    checksum += measure(method, iso, poly, prep, eval, single);
    std::printf("%-26s %12.1f %12.1f %12.1f %12.1f\n", "spot cos^64 (polynomial)", prep, eval, prep + eval, single);
    checksum += measure(method, iso, cone, prep, eval, single);
    std::printf("%-26s %12.1f %12.1f %12.1f %12.1f\n", "cone 10° (compact, ς^4)", prep, eval, prep + eval, single);
  }
  std::printf("(checksum %.6g)\n", checksum);
  return haze::cli::exit_ok;
}

haze::cli::Registration reg{
    "bench", "Benchmarks: 'haze bench airlight' (Table 4 modes against the paper's GPU), 'haze bench order' (cost against order)",
    [](CLI::App& sub) -> haze::cli::CommandBody {
      auto seconds = std::make_shared<double>(0.2);
      auto threads = std::make_shared<int>(2);
      auto intervals = std::make_shared<int>(4);
      auto* air = sub.add_subcommand("airlight", "scalar and batched segment rates for the paper's Table 4 modes and order 64, 1..T threads, against the paper's GPU fps");
      air->add_option("--seconds", *seconds, "time per measurement")->check(CLI::PositiveNumber);
      air->add_option("--threads", *threads, "measure 1..T threads")->check(CLI::Range(1, 256));
      air->add_option("--intervals", *intervals, "lit intervals per (ray, light); lanes per batch = 3 x this")->check(CLI::Range(1, 1024));
      auto* ord = sub.add_subcommand("order", "ns per segment against total order (1 to 128), prepare and per-interval cost");
      auto csv = std::make_shared<std::string>();
      auto paper = std::make_shared<bool>(false);
      ord->add_option("--seconds", *seconds, "time per measurement")->check(CLI::PositiveNumber);
      ord->add_option("--csv", *csv, "also write the table as CSV");
      ord->add_flag("--paper", *paper, "include the paper's formula (orders ≤ 24)");
      sub.require_subcommand(1);
      return [=, &sub]() -> int {
        if (sub.got_subcommand("order")) return run_bench_order(*seconds, *csv, *paper);
        return run_bench_airlight(*seconds, *threads, *intervals);
      };
    }};

}  // namespace
