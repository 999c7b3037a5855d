// haze bench auto: measures the cost model of auto:TOL (methods/auto.hpp) on random segments
// that are not the test tables, fits its constants by weighted least squares, and reports how
// its choice compares with each of its two parts and with the per-segment best (the oracle),
// all from the timings of this run: auto(compiled) and auto(fitted) sum the measured time of
// the part each model picks (the choice's quality alone); auto(timed) is auto:TOL itself timed,
// its decision's own cost included.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "command.hpp"
#include "haze/airlight/closed_form.hpp"
#include "haze/airlight/cosine_polynomial.hpp"
#include "haze/airlight/moments.hpp"
#include "haze/methods/auto.hpp"
#include "haze/methods/quadrature.hpp"

namespace {

namespace al = haze::airlight;
namespace hm = haze::methods;
using clock_type = std::chrono::steady_clock;

struct Options {
  int count = 3000;
  unsigned seed = 1;
  double min_ns = 20000;
};

struct Sample {
  al::RayLightGeometry geometry;
  int phase = 0, light = 0;  // indices into the polynomial sets
  double sigma_t = 0, t0 = 0, t1 = 0;
};

// The polynomials: phases and lights of the kinds the stress tables use (isotropic, Rayleigh,
// Henyey–Greenstein truncated at 8-64, random decaying Legendre series; spots ς^n, random
// Legendre lights), so that the orders cover 0..112.
struct Polynomials {
  std::vector<al::CosinePolynomial> phases, lights;
  explicit Polynomials(std::mt19937_64& rng) {
    std::uniform_real_distribution<double> u(0, 1);
    phases.push_back(al::CosinePolynomial::from_legendre(std::vector<double>{1.0}));
    phases.push_back(al::CosinePolynomial::from_legendre(std::vector<double>{1.0, 0.0, 0.5}));
    for (int n : {8, 16, 32, 64}) phases.push_back(al::phase::henyey_greenstein(0.2 + 0.7 * u(rng), n));
    for (int n : {3, 6, 12, 24, 32}) {
      std::vector<double> c(n + 1);
      for (int k = 0; k <= n; ++k) c[k] = (k == 0 ? 1.0 : (2 * u(rng) - 1) * std::pow(0.85, k));
      phases.push_back(al::CosinePolynomial::from_legendre(c));
    }
    lights.push_back(al::CosinePolynomial::from_legendre(std::vector<double>{1.0}));
    for (int n : {2, 4, 8, 16, 32, 48}) lights.push_back(al::distribution::spot(n));
    for (int n : {1, 3, 6, 12, 24, 48}) {
      std::vector<double> c(n + 1);
      for (int k = 0; k <= n; ++k) c[k] = (k == 0 ? 1.0 : (2 * u(rng) - 1) * std::pow(0.9, k));
      lights.push_back(al::CosinePolynomial::from_legendre(c));
    }
  }
};

std::vector<Sample> random_samples(int count, std::mt19937_64& rng, const Polynomials& poly) {
  std::uniform_real_distribution<double> u(0, 1);
  std::normal_distribution<double> g(0, 1);
  std::vector<Sample> out;
  for (int i = 0; i < count; ++i) {
    Sample s;
    const double h = std::pow(10.0, -2 + 3 * u(rng));
    haze::Vec3 axis{g(rng), g(rng), g(rng)};
    const double len = std::sqrt(axis.x * axis.x + axis.y * axis.y + axis.z * axis.z);
    axis = {axis.x / len, axis.y / len, axis.z / len};
    const haze::Vec3 light{-20 + 40 * u(rng), h, 0};
    s.geometry = al::ray_light_geometry({0, 0, 0}, {1, 0, 0}, light, axis);
    s.phase = static_cast<int>(u(rng) * poly.phases.size());
    s.light = static_cast<int>(u(rng) * poly.lights.size());
    s.t0 = u(rng) < 0.3 ? 0.0 : 10 * u(rng);
    s.t1 = u(rng) < 0.2 ? std::numeric_limits<double>::infinity() : s.t0 + std::pow(10.0, -3 + 4.7 * u(rng));
    s.sigma_t = u(rng) < 0.03 ? 0.0 : std::pow(10.0, -4 + 6.5 * u(rng)) / h;
    out.push_back(s);
  }
  return out;
}

// ns of f(), repeated until the batch takes min_ns, the fastest of three batches.
template <class F>
double time_ns(F&& f, double min_ns, double& sink) {
  long reps = 1;
  auto batch = [&](long n) {
    const auto start = clock_type::now();
    for (long i = 0; i < n; ++i) sink += f();
    return std::chrono::duration<double, std::nano>(clock_type::now() - start).count();
  };
  for (;;) {
    const double ns = batch(reps);
    if (ns >= min_ns || reps >= (1L << 26)) return std::min({ns, batch(reps), batch(reps)}) / reps;
    reps = ns > 0 ? std::max(reps * 2, static_cast<long>(reps * 1.2 * min_ns / ns)) : reps * 16;
  }
}

// Weighted least squares min Σ ((x_i·β - y_i)/y_i)² by the normal equations (a few unknowns).
std::vector<double> fit(const std::vector<std::vector<double>>& x, const std::vector<double>& y) {
  if (x.empty()) return {};
  const std::size_t m = x[0].size();
  std::vector<std::vector<double>> a(m, std::vector<double>(m + 1, 0.0));
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double w = 1 / (y[i] * y[i]);
    for (std::size_t r = 0; r < m; ++r) {
      for (std::size_t c = 0; c < m; ++c) a[r][c] += w * x[i][r] * x[i][c];
      a[r][m] += w * x[i][r] * y[i];
    }
  }
  for (std::size_t c = 0; c < m; ++c) {  // Gaussian elimination with partial pivoting
    std::size_t p = c;
    for (std::size_t r = c + 1; r < m; ++r)
      if (std::abs(a[r][c]) > std::abs(a[p][c])) p = r;
    std::swap(a[c], a[p]);
    if (a[c][c] == 0) continue;
    for (std::size_t r = 0; r < m; ++r)
      if (r != c) {
        const double f = a[r][c] / a[c][c];
        for (std::size_t k = c; k <= m; ++k) a[r][k] -= f * a[c][k];
      }
  }
  std::vector<double> beta(m);
  for (std::size_t r = 0; r < m; ++r) beta[r] = a[r][r] != 0 ? a[r][m] / a[r][r] : 0.0;
  return beta;
}

int run(const Options& o) {
  std::mt19937_64 rng(o.seed);
  const Polynomials poly(rng);
  const std::vector<Sample> samples = random_samples(o.count, rng, poly);
  const double tols[] = {1e-3, 1e-6, 1e-9, 1e-12};
  struct Measured {
    double prep = 0, closed_form = 0, graded[4] = {}, nodes[4] = {}, automatic[4] = {};
    al::RoutePlan route;
    double np = 0, nd = 0;
  };
  std::vector<Measured> meas(samples.size());
  double sink = 0;
  al::ClosedFormMethod cf;
  std::vector<std::unique_ptr<hm::GradedQuadrature>> graded;
  std::vector<std::unique_ptr<hm::AutoMethod>> autos;
  for (double t : tols) {
    graded.push_back(hm::make_graded_quadrature(t));
    autos.push_back(std::make_unique<hm::AutoMethod>(t));
  }
  std::printf("haze bench auto: %d random segments (seed %u), one thread, >= %.0f ns per timing\n", o.count, o.seed,
              o.min_ns);
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const Sample& s = samples[i];
    const auto& ph = poly.phases[s.phase];
    const auto& li = poly.lights[s.light];
    Measured& m = meas[i];
    m.np = ph.order() + 1.0;
    m.nd = li.order() + 1.0;
    m.prep = time_ns([&] { cf.prepare(s.geometry, ph, li); return 0.0; }, o.min_ns, sink);
    m.closed_form = time_ns([&] { cf.prepare(s.geometry, ph, li); return cf.evaluate(s.sigma_t, s.t0, s.t1); },
                            o.min_ns, sink);
    m.route = al::plan_route(al::segment_ends(s.geometry, s.sigma_t, s.t0, s.t1),
                             static_cast<std::size_t>(ph.order() + li.order()));
    for (int k = 0; k < 4; ++k) {
      auto& q = *graded[k];
      q.prepare(s.geometry, ph, li);
      m.nodes[k] = q.planned_nodes(s.sigma_t, s.t0, s.t1);
      m.graded[k] = time_ns([&] { q.prepare(s.geometry, ph, li); return q.evaluate(s.sigma_t, s.t0, s.t1); },
                            o.min_ns, sink);
      auto& a = *autos[k];
      m.automatic[k] = time_ns([&] { a.prepare(s.geometry, ph, li); return a.evaluate(s.sigma_t, s.t0, s.t1); },
                               o.min_ns, sink);
    }
  }
  // Fits: prepare; each route's evaluation (closed form minus its prepare); graded over all tolerances.
  std::vector<std::vector<double>> xp, xz, xs, xf, xo, xg;
  std::vector<double> yp, yz, ys, yf, yo, yg;
  for (const Measured& m : meas) {
    const double n1 = m.np + m.nd - 1;
    xp.push_back({1, m.nd * m.nd, m.np * m.nd});
    yp.push_back(m.prep);
    const double e = std::max(1.0, m.closed_form - m.prep);
    switch (m.route.route) {
      case al::MomentRoute::zero_extinction: xz.push_back({1, n1}); yz.push_back(e); break;
      case al::MomentRoute::short_interval:
        if (m.route.pieces > 0) {
          xs.push_back({m.route.pieces, m.route.pieces * n1});
          ys.push_back(e);
        }
        break;
      case al::MomentRoute::forward: xf.push_back({1, n1}); yf.push_back(e); break;
      case al::MomentRoute::olver: xo.push_back({1, m.route.olver_steps}); yo.push_back(e); break;
    }
    for (int k = 0; k < 4; ++k)
      if (m.nodes[k] > 0) {
        xg.push_back({1, m.nodes[k], m.nodes[k] * (m.np + m.nd)});
        yg.push_back(m.graded[k]);
      }
  }
  const auto bp = fit(xp, yp), bz = fit(xz, yz), bs = fit(xs, ys), bf = fit(xf, yf), bo = fit(xo, yo),
             bg = fit(xg, yg);
  auto at = [](const std::vector<double>& b, std::size_t i) { return i < b.size() ? std::max(0.0, b[i]) : 0.0; };
  const hm::AutoCostModel fitted{at(bp, 0), at(bp, 1), at(bp, 2), at(bz, 0), at(bz, 1), at(bs, 0), at(bs, 1),
                                 at(bf, 0), at(bf, 1), at(bo, 0), at(bo, 1), at(bg, 0), at(bg, 1), at(bg, 2)};
  std::printf("rows per route: H=0 %zu, short %zu, forward %zu, olver %zu\n", yz.size(), ys.size(), yf.size(),
              yo.size());
  std::printf("fitted model (ns; negative fits clamped to 0), as in methods/src/auto.cpp:\n"
              "  {%.4g, %.4g, %.4g,  %.4g, %.4g,  %.4g, %.4g,  %.4g, %.4g,  %.4g, %.4g,  %.4g, %.4g, %.4g}\n",
              fitted.p0, fitted.p1, fitted.p2, fitted.z0, fitted.z1, fitted.s0, fitted.s1, fitted.f0, fitted.f1,
              fitted.o0, fitted.o1, fitted.g0, fitted.g1, fitted.g2);
  // The choice of the compiled-in model and of the model just fitted, against each part and the oracle.
  const hm::AutoCostModel compiled = hm::measured_auto_cost_model();
  std::printf("%-8s %12s %12s %12s %14s %14s %12s %8s\n", "tol", "closed-form", "graded", "oracle",
              "auto(compiled)", "auto(fitted)", "auto(timed)", "cf-pick");
  for (int k = 0; k < 4; ++k) {
    double sum_cf = 0, sum_g = 0, sum_best = 0, sum_auto[2] = {0, 0}, sum_timed = 0;
    int picks = 0;
    for (std::size_t i = 0; i < meas.size(); ++i) {
      const Measured& m = meas[i];
      sum_cf += m.closed_form;
      sum_g += m.graded[k];
      sum_best += std::min(m.closed_form, m.graded[k]);
      sum_timed += m.automatic[k];
      for (int w = 0; w < 2; ++w) {
        const hm::AutoCostModel& c = w == 0 ? compiled : fitted;
        const double n1 = m.np + m.nd - 1;
        double route = 0;
        switch (m.route.route) {
          case al::MomentRoute::zero_extinction: route = c.z0 + c.z1 * n1; break;
          case al::MomentRoute::short_interval: route = m.route.pieces * (c.s0 + c.s1 * n1); break;
          case al::MomentRoute::forward: route = c.f0 + c.f1 * n1; break;
          case al::MomentRoute::olver: route = c.o0 + c.o1 * m.route.olver_steps; break;
        }
        const double pc = route + c.p0 + c.p1 * m.nd * m.nd + c.p2 * m.np * m.nd;
        const double pg = c.g0 + m.nodes[k] * (c.g1 + c.g2 * (m.np + m.nd));
        const bool pick_cf = pc < pg;
        sum_auto[w] += pick_cf ? m.closed_form : m.graded[k];
        if (w == 0) picks += pick_cf;
      }
    }
    const double n = static_cast<double>(meas.size());
    std::printf("%-8.0e %12.0f %12.0f %12.0f %14.0f %14.0f %12.0f %8d   (mean ns per segment)\n", tols[k],
                sum_cf / n, sum_g / n, sum_best / n, sum_auto[0] / n, sum_auto[1] / n, sum_timed / n, picks);
  }
  std::printf("(checksum %.6g)\n", sink);
  return haze::cli::exit_ok;
}

haze::cli::NestedRegistration reg{
    "bench", "auto",
    "Fits auto:TOL's cost model on random segments (not the test tables) and compares its choice with closed-form, "
    "graded:TOL and the per-segment best",
    [](CLI::App& sub) -> haze::cli::CommandBody {
      auto o = std::make_shared<Options>();
      sub.add_option("--count", o->count, "random segments (default 3000)")->check(CLI::Range(10, 1000000));
      sub.add_option("--seed", o->seed, "random seed (default 1)");
      sub.add_option("--min-ns", o->min_ns, "minimum time per measurement in ns (default 20000)")
          ->check(CLI::PositiveNumber);
      return [o] { return run(*o); };
    }};

}  // namespace
