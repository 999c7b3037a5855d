// haze bench circle: the per-(ray, light) set-up of an asymmetric (spherical-harmonic) light
// against a rotationally symmetric one of the same degree.
//
//   haze bench circle [--seconds S]
//
// For degrees 0, 2, 4, 8, 16, 24, 32, 48, 64: nanoseconds per call of
//  - trig_coefficients (closed_form.hpp): the zonal distribution's trigonometric coefficients
//    along a ray (Clenshaw on cosine-series coefficients, O(N²/2));
//  - ray_light_coefficients (spherical.hpp): the same for a full SH expansion of that degree
//    ((N + 1) evaluations of O(N²) and an O(N²) transform, O(N³));
// and their ratio. Each call gets a different (ray, light) pair from a fixed pseudo-random set;
// one thread; each measurement repeated until --seconds (default 0.2) have elapsed. A checksum
// of the results is printed so that the work cannot be optimised away.
#include <chrono>
#include <cmath>
#include <complex>
#include <cstdio>
#include <memory>
#include <random>
#include <vector>

#include "command.hpp"
#include "haze/airlight/closed_form.hpp"
#include "haze/airlight/cosine_polynomial.hpp"
#include "haze/airlight/spherical.hpp"

namespace {

namespace al = haze::airlight;
using haze::Vec3;

struct Pair {
  Vec3 e_c, v;
};

template <class F>
double ns_per_call(double seconds, std::size_t pairs, F&& f) {
  using clock = std::chrono::steady_clock;
  std::size_t calls = 0;
  const auto t0 = clock::now();
  double elapsed = 0;
  do {
    for (std::size_t i = 0; i < pairs; ++i) f(i);
    calls += pairs;
    elapsed = std::chrono::duration<double>(clock::now() - t0).count();
  } while (elapsed < seconds);
  return elapsed * 1e9 / static_cast<double>(calls);
}

int run(double seconds) {
  std::mt19937_64 rng(2026);
  std::normal_distribution<double> g;
  auto unit = [&] { return haze::normalized(Vec3{g(rng), g(rng), g(rng)}); };
  std::vector<Pair> pairs(256);
  for (Pair& p : pairs) {
    p.e_c = unit();
    p.v = haze::normalized(cross(p.e_c, unit()));
  }
  const al::LightFrame frame{haze::normalized(Vec3{0.1, -0.2, -1}), {1, 0, 0}};
  std::printf("%-7s %16s %20s %8s\n", "degree", "zonal ns/call", "spherical ns/call", "ratio");
  double checksum = 0;
  for (int n : {0, 2, 4, 8, 16, 24, 32, 48, 64}) {
    std::uniform_real_distribution<double> u(-1, 1);
    std::vector<double> b(n + 1), a(static_cast<std::size_t>(n + 1) * (n + 1));
    for (double& x : b) x = u(rng) / (1 + 0.1 * (&x - b.data()));
    for (double& x : a) x = u(rng) * 0.05;
    b[0] = a[0] = 1;
    const auto zonal = al::CosinePolynomial::from_legendre(b);
    const auto sh = al::SphericalHarmonics::from_coefficients(a);
    std::vector<std::complex<double>> out;
    std::vector<double> scratch;
    al::CircleWorkspace ws;
    const double tz = ns_per_call(seconds, pairs.size(), [&](std::size_t i) {
      al::trig_coefficients(zonal, dot(frame.axis, pairs[i].v), dot(frame.axis, pairs[i].e_c), out, scratch);
      checksum += out.back().real();
    });
    const double ts = ns_per_call(seconds, pairs.size(), [&](std::size_t i) {
      al::ray_light_coefficients(sh, frame, pairs[i].e_c, pairs[i].v, out, ws);
      checksum += out.back().real();
    });
    std::printf("%-7d %16.1f %20.1f %8.1f\n", n, tz, ts, ts / tz);
  }
  std::printf("(checksum %.6g)\n", checksum);
  return haze::cli::exit_ok;
}

haze::cli::NestedRegistration reg{
    "bench", "circle",
    "per-(ray, light) trigonometric coefficients: spherical-harmonic lights against zonal ones, by degree",
    [](CLI::App& sub) -> haze::cli::CommandBody {
      auto seconds = std::make_shared<double>(0.2);
      sub.add_option("--seconds", *seconds, "time per measurement (default 0.2)")->check(CLI::PositiveNumber);
      return [seconds] { return run(*seconds); };
    }};

}  // namespace
