// Property test of the closed-form segment integral over the whole valid domain (issue 9,
// item 2): 10⁶ random queries, each asserted finite, not above the conventions' upper bound
// B (conventions §3) and, where Φ·D ≥ 0, not below zero, both within a rounding margin:
//
//   -1e-12·B ≤ L ≤ (1 + 1e-9)·B    (Φ, D ≥ 0),      |L| ≤ (1 + 1e-9)·B    (signed Φ or D),
//
// each with an absolute floor of 1e-300 (values in the subnormal range carry fewer digits).
// The margins are the documented accuracy (mixed error ≤ 1e-12 to total order 12, ≤ 1e-9 on
// the high-order table: an error of tol·(|L| + 1e-3·B) moves L by at most ~tol·B).
//
// Domain, drawn from a fixed seed (the same queries on every run):
//  - phases: isotropic, Rayleigh, hazy and murky Mie, Eddington (1 + a1 μ), Henyey-Greenstein
//    truncated at orders 1..1024 and by tolerance, random Legendre series (signed) and random
//    non-negative power series, two-piece phases; light distributions: isotropic, light ball,
//    spots ς^n (n even ≤ 1024), compact spots ς^n on [c, 1], random Legendre and power series,
//    two-piece distributions. Every polynomial order up to the supported maximum 1024 occurs,
//    but queries are weighted to low order (per side: 96.6 % order ≤ 32, 3 % order 33..160, 0.4 %
//    order 161..1024) so that 10⁶ queries run in seconds; the high-order share is still ~8000
//    queries.
//  - geometry: scene scale 1e-3..1e3; the light on the ray's line (before, at or after the
//    eye), 1e-12..1e-3 of the scale from it, or 1e-3..10 scales away; random axes, also
//    exactly along or across the ray; σt = 0 exactly, H = σt·h from 1e-8 to 1e4 (above ~700
//    every result underflows, and must still be finite), and σt·|eye - light| from 1e-6 to
//    700 independently of h; segments [0, ∞), [t0, ∞), [0, t1], around the
//    closest approach at 1e-6..1e6 h, of relative length 1e-15..1, and of zero length.
//
// The test prints the count, the worst ratios L/B and the share of each kind; a failure prints
// the query as a `haze airlight` line.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <mutex>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "haze/airlight/cosine_polynomial.hpp"
#include "haze/airlight/geometry.hpp"
#include "haze/airlight/method.hpp"
#include "haze/airlight/piecewise.hpp"
#include "haze/methods/registry.hpp"

namespace {

namespace al = haze::airlight;
using Rng = std::mt19937_64;

constexpr double inf = std::numeric_limits<double>::infinity();
constexpr double pi = 3.14159265358979323846;

double uniform(Rng& rng, double a, double b) {
  return a + (b - a) * (static_cast<double>(rng() >> 11) * 0x1p-53);
}
double log_uniform(Rng& rng, double lo, double hi) {
  return std::pow(10.0, uniform(rng, std::log10(lo), std::log10(hi)));
}
int integer(Rng& rng, int lo, int hi) { return lo + static_cast<int>(rng() % (hi - lo + 1)); }

haze::Vec3 unit(Rng& rng) {
  for (;;) {
    const haze::Vec3 v{uniform(rng, -1, 1), uniform(rng, -1, 1), uniform(rng, -1, 1)};
    const double l = haze::length(v);
    if (l > 0.1 && l <= 1) return (1 / l) * v;
  }
}

// One phase function or light distribution of the pool, with what the check needs.
struct Function {
  std::string text;  // as a haze airlight JSON value (for failure reports)
  al::PiecewiseCosine f;
  double max_abs = 0;
  bool nonnegative = true;
  int order = 0;
};

std::string legendre_text(const std::vector<double>& c) {
  std::string s = "{\"legendre\":[";
  for (std::size_t i = 0; i < c.size(); ++i) {
    char b[32];
    std::snprintf(b, sizeof b, "%s%.17g", i ? "," : "", c[i]);
    s += b;
  }
  return s + "]}";
}

Function make(std::string text, al::PiecewiseCosine f) {
  Function r;
  r.text = std::move(text);
  r.max_abs = f.max_abs();
  r.order = f.order();
  for (const auto& p : f.pieces()) r.nonnegative = r.nonnegative && p.poly.min_value() >= 0;
  r.f = std::move(f);
  return r;
}

// Random order in [lo, hi], log-uniform, with both ends drawn now and then.
int order_in(Rng& rng, int lo, int hi) {
  const int k = integer(rng, 0, 9);
  if (k == 0) return lo;
  if (k == 1) return hi;
  return std::clamp(static_cast<int>(std::lround(log_uniform(rng, lo, hi))), lo, hi);
}

// Random Legendre coefficients: decaying (smooth) or not, signed.
std::vector<double> random_legendre(Rng& rng, int order, double c0) {
  std::vector<double> c(order + 1);
  const double decay = uniform(rng, 0, 1) < 0.5 ? uniform(rng, 0.5, 1) : 1;
  double scale = 1;
  for (int n = 0; n <= order; ++n, scale *= decay) c[n] = n == 0 ? c0 : scale * uniform(rng, -1, 1);
  return c;
}

// One phase function with order in [lo, hi] (the named ones for hi ≤ 32).
Function random_phase(Rng& rng, int lo, int hi) {
  const int kind = integer(rng, 0, hi <= 32 ? 9 : 4);
  const int n = order_in(rng, lo, hi);
  char b[160];
  switch (kind) {
    case 0: {
      const double g = uniform(rng, -0.995, 0.995);
      std::snprintf(b, sizeof b, "{\"hg\":%.17g,\"order\":%d}", g, n);
      return make(b, al::phase::henyey_greenstein(g, n));
    }
    case 1: {
      const std::vector<double> a = random_legendre(rng, n, 1);
      std::vector<double> c(a);
      for (double& x : c) x /= 4 * pi;
      return make("phase " + legendre_text(a), al::CosinePolynomial::from_legendre(c));
    }
    case 2: {  // non-negative powers of μ: p(μ) ≥ 0 on [0, 1] only; min_value decides
      std::vector<double> p(n + 1);
      for (double& x : p) x = uniform(rng, 0, 1) < 0.3 ? uniform(rng, 0, 1) : 0;
      p[n] = uniform(rng, 0.1, 1);
      std::string s = "{\"power\":[";
      for (int i = 0; i <= n; ++i) s += (i ? "," : "") + std::to_string(p[i]);
      return make(s + "]}", al::CosinePolynomial::from_power(p));
    }
    case 3: {  // two pieces split at a random cosine
      const double c = uniform(rng, -0.9, 0.9), g = uniform(rng, -0.9, 0.9);
      std::snprintf(b, sizeof b, "{\"pieces\": hg %.17g order %d on [-1, %.17g], isotropic above}", g, n, c);
      return make(b, al::PiecewiseCosine::from_pieces({{-1.0, c, al::phase::henyey_greenstein(g, n)},
                                                       {c, 1.0, al::phase::isotropic()}}));
    }
    case 4: {
      const double g = uniform(rng, -0.99, 0.99), tol = log_uniform(rng, 1e-8, 1e-1);
      std::snprintf(b, sizeof b, "{\"hg\":%.17g,\"tol\":%.17g}", g, tol);
      Function f = make(b, al::phase::henyey_greenstein_tol(g, tol, hi));
      return f;
    }
    case 5: return make("\"isotropic\"", al::phase::isotropic());
    case 6: return make("\"rayleigh\"", al::phase::rayleigh());
    case 7: return make("\"hazy-mie\"", al::phase::hazy_mie());
    case 8: return make("\"murky-mie\"", al::phase::murky_mie());
    default: {
      const double a1 = uniform(rng, -1, 1);
      std::snprintf(b, sizeof b, "{\"legendre\":[1,%.17g]}", a1);
      return make(b, al::phase::linear_anisotropic(a1));
    }
  }
}

Function random_distribution(Rng& rng, int lo, int hi) {
  const int kind = integer(rng, 0, hi <= 16 ? 6 : 4);
  const int n = order_in(rng, lo, hi);
  char b[160];
  switch (kind) {
    case 0: {
      const int e = std::min(hi - hi % 2, std::max(lo + lo % 2, n + n % 2));
      std::snprintf(b, sizeof b, "{\"spot\":%d}", e);
      return make(b, al::distribution::spot(e));
    }
    case 1: {
      const double c = uniform(rng, 0, 1) < 0.2 ? 0.0 : uniform(rng, -0.99, 0.999);
      std::snprintf(b, sizeof b, "{\"spot\":%d,\"cutoff\":%.17g}", n, c);
      return make(b, al::distribution::compact_spot(n, c));
    }
    case 2: {
      const std::vector<double> c = random_legendre(rng, n, uniform(rng, 0, 1));
      return make(legendre_text(c), al::distribution::legendre(c));
    }
    case 3: {  // two pieces: a spot inside a cone, a dimmer polynomial outside
      const double c = uniform(rng, -0.5, 0.99);
      std::snprintf(b, sizeof b, "{\"pieces\": 0.2 on [-1, %.17g], spot %d above}", c, n);
      std::vector<double> p(n + 1, 0.0);
      p[n] = 1;
      return make(b, al::PiecewiseCosine::from_pieces(
                         {{-1.0, c, al::CosinePolynomial() * 0.2}, {c, 1.0, al::CosinePolynomial::from_power(p)}}));
    }
    case 4: {
      std::vector<double> p(n + 1);
      for (double& x : p) x = uniform(rng, 0, 1) < 0.3 ? uniform(rng, -1, 1) : 0;
      p[n] = uniform(rng, 0.1, 1);
      std::string s = "{\"power\":[";
      for (int i = 0; i <= n; ++i) s += (i ? "," : "") + std::to_string(p[i]);
      return make(s + "]}", al::CosinePolynomial::from_power(p));
    }
    case 5: return make("\"light-ball\"", al::distribution::light_ball());
    default: return make("\"isotropic\"", al::distribution::isotropic());
  }
}

// The pools: low (order ≤ 32 / 16), middle (33..160 / 17..160) and high (161..1024) orders.
struct Pools {
  std::vector<Function> phase[3], light[3];
};

Pools make_pools() {
  Rng rng(20261214);
  Pools p;
  const int lo[3] = {0, 33, 161}, hi[3] = {32, 160, 1024}, count[3] = {300, 60, 16};
  for (int g = 0; g < 3; ++g)
    for (int i = 0; i < count[g]; ++i) {
      p.phase[g].push_back(random_phase(rng, lo[g], hi[g]));
      p.light[g].push_back(random_distribution(rng, g == 0 ? 0 : lo[g], g == 0 ? 16 : hi[g]));
    }
  // The supported maximum itself on both sides.
  p.phase[2].push_back(make("{\"hg\":0.97,\"order\":1024}", al::phase::henyey_greenstein(0.97, 1024)));
  p.light[2].push_back(make("{\"spot\":1024}", al::distribution::spot(1024)));
  return p;
}

const Function& pick(Rng& rng, const std::vector<Function> (&groups)[3]) {
  const double u = uniform(rng, 0, 1);
  const auto& g = groups[u < 0.966 ? 0 : u < 0.996 ? 1 : 2];
  return g[rng() % g.size()];
}

struct Query {
  haze::Vec3 eye, dir, light, axis;
  double sigma_t = 0, t0 = 0, t1 = inf;
  const Function* phase = nullptr;
  const Function* light_d = nullptr;
  std::string kind;
};

std::string vec_text(haze::Vec3 v) {
  char b[160];
  std::snprintf(b, sizeof b, "[%.17g,%.17g,%.17g]", v.x, v.y, v.z);
  return b;
}

std::string query_text(const Query& q) {
  char b[160];
  std::string t1 = std::isinf(q.t1) ? "\"inf\"" : (std::snprintf(b, sizeof b, "%.17g", q.t1), std::string(b));
  std::snprintf(b, sizeof b, "%.17g", q.t0);
  std::string s = "{\"eye\":" + vec_text(q.eye) + ",\"dir\":" + vec_text(q.dir) + ",\"t0\":" + b + ",\"t1\":" + t1;
  s += ",\"light\":{\"position\":" + vec_text(q.light) + ",\"axis\":" + vec_text(q.axis) +
       ",\"distribution\":" + q.light_d->text + "}";
  std::snprintf(b, sizeof b, "%.17g", q.sigma_t);
  return s + ",\"medium\":{\"sigma_s\":" + b + ",\"phase\":" + q.phase->text + "}} (" + q.kind + ")";
}

Query random_query(Rng& rng, const Pools& pools) {
  Query q;
  const double scale = log_uniform(rng, 1e-3, 1e3);
  q.eye = {uniform(rng, -scale, scale), uniform(rng, -scale, scale), uniform(rng, -scale, scale)};
  q.dir = unit(rng);
  // A unit vector across the ray.
  haze::Vec3 across = haze::cross(q.dir, unit(rng));
  across = (1 / haze::length(across)) * across;
  const double x_h = scale * uniform(rng, -3, 3);
  const int where = integer(rng, 0, 9);
  double h;
  if (where < 2) {
    h = 0, q.kind = "on the line";
  } else if (where < 5) {
    h = scale * log_uniform(rng, 1e-12, 1e-3), q.kind = "near";
  } else {
    h = scale * log_uniform(rng, 1e-3, 10), q.kind = "far";
  }
  q.light = q.eye + x_h * q.dir + h * across;
  const int a = integer(rng, 0, 9);
  q.axis = a == 0 ? q.dir : a == 1 ? -1.0 * q.dir : a == 2 ? across : unit(rng);
  // Extinction: exactly 0 now and then; H = σt·h in [1, 1e4] (results mostly underflow: they
  // must still be finite); σt·|eye - light| in [1e-6, 700] (where results do not underflow);
  // H in [1e-8, 100].
  const int s = integer(rng, 0, 9);
  const double d_light = haze::length(q.light - q.eye);
  if (s == 0) q.sigma_t = 0;
  else if (s == 1 && h > 0) q.sigma_t = log_uniform(rng, 1, 1e4) / h;
  else if (s < 6 || !(h > 0)) q.sigma_t = log_uniform(rng, 1e-6, 700) / std::max(d_light, 1e-3 * scale);
  else q.sigma_t = log_uniform(rng, 1e-8, 100) / h;
  // Segment.
  const double len = scale * log_uniform(rng, 1e-6, 1e2);
  const double hh = std::max(h, 1e-9 * scale);
  switch (integer(rng, 0, 6)) {
    case 0: q.t0 = 0, q.t1 = inf; break;
    case 1: q.t0 = scale * log_uniform(rng, 1e-9, 10), q.t1 = inf; break;
    case 2: q.t0 = 0, q.t1 = len; break;
    case 3: {  // around the closest approach
      const double u0 = log_uniform(rng, 1e-6, 1e6) * (integer(rng, 0, 1) ? 1 : -1);
      const double u1 = u0 + log_uniform(rng, 1e-6, 1e6);
      q.t0 = std::max(0.0, x_h + hh * u0), q.t1 = std::max(q.t0, x_h + hh * u1);
      break;
    }
    case 4: {  // short against its start
      q.t0 = std::max(0.0, x_h + scale * uniform(rng, -1, 1));
      q.t1 = q.t0 + std::max(q.t0, scale) * log_uniform(rng, 1e-15, 1);
      break;
    }
    case 5:  // zero length now and then, else short against the scale
      q.t0 = std::max(0.0, x_h + scale * uniform(rng, -1, 1));
      q.t1 = integer(rng, 0, 4) == 0 ? q.t0 : q.t0 + scale * log_uniform(rng, 1e-12, 1e-3);
      break;
    default: q.t0 = scale * uniform(rng, 0, 5), q.t1 = q.t0 + len; break;
  }
  q.phase = &pick(rng, pools.phase);
  q.light_d = &pick(rng, pools.light);
  return q;
}

struct Stats {
  double seconds_by_order[3] = {0, 0, 0};  // by the higher of the two sides' order groups
  std::vector<std::pair<double, std::string>> slowest;
  long count = 0, high_order = 0, max_order_side = 0, failures = 0, zero_bound = 0;
  double worst_ratio = -inf, worst_negative = 0;  // max L/B; min L/B where Φ·D ≥ 0
  std::string worst_query, negative_query;
  std::vector<std::string> failed;
};

// Runs n random queries through `method_name` (through the piecewise splitter, as haze airlight
// does). `lower` and `upper` are the margins: L ≥ -lower·B (Φ, D ≥ 0) and L ≤ (1 + upper)·B.
void run(const Pools& pools, std::uint64_t seed, long n, Stats& st, const std::string& method_name = "closed-form",
         double lower = 1e-12, double upper = 1e-9) {
  Rng rng(seed);
  auto owned = haze::methods::make_piecewise_method(method_name);
  al::PiecewiseMethod& method = *owned;
  for (long i = 0; i < n; ++i) {
    const Query q = random_query(rng, pools);
    const auto start = std::chrono::steady_clock::now();
    const al::RayLightGeometry g = al::ray_light_geometry(q.eye, q.dir, q.light, q.axis);
    method.prepare(g, q.phase->f, q.light_d->f);
    const double L = method.evaluate(q.sigma_t, q.t0, q.t1);
    const double B = al::segment_bound(g, q.sigma_t, q.t0, q.t1, q.phase->max_abs, q.light_d->max_abs);
    const double sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const int og = std::max(q.phase->order, q.light_d->order) > 160 ? 2 : std::max(q.phase->order, q.light_d->order) > 32 ? 1 : 0;
    st.seconds_by_order[og] += sec;
    if (sec > 1e-3) st.slowest.emplace_back(sec, query_text(q));
    const bool nonneg = q.phase->nonnegative && q.light_d->nonnegative;
    ++st.count;
    const int order = q.phase->order + q.light_d->order;
    st.high_order += order > 320;
    st.max_order_side = std::max<long>(st.max_order_side, std::max(q.phase->order, q.light_d->order));
    bool ok = std::isfinite(L) && std::isfinite(B) && B >= 0;
    // An absolute floor at the subnormal range, where values carry fewer digits.
    constexpr double floor = 1e-300;
    if (ok) {
      st.zero_bound += B == 0;
      ok = L <= (1 + upper) * B + floor && L >= (nonneg ? -lower * B : -(1 + upper) * B) - floor;
    }
    if (ok && B > floor) {
      const double r = L / B;
      if (r > st.worst_ratio) st.worst_ratio = r, st.worst_query = query_text(q);
      if (nonneg && r < st.worst_negative) st.worst_negative = r, st.negative_query = query_text(q);
    }
    if (!ok) {
      ++st.failures;
      if (st.failed.size() < 10) {
        char b[96];
        std::snprintf(b, sizeof b, "L = %.17g, B = %.17g: ", L, B);
        st.failed.push_back(b + query_text(q));
      }
    }
  }
}

TEST(Property, MillionRandomSegmentsAreFiniteAndWithinTheBound) {
  const Pools pools = make_pools();
  const char* env = std::getenv("HAZE_PROPERTY_QUERIES");
  const long total = env ? std::atol(env) : 1'000'000;
  constexpr int threads = 2;
  Stats parts[threads];
  std::vector<std::thread> workers;
  for (int t = 0; t < threads; ++t)
    workers.emplace_back([&, t] { run(pools, 977 + t, total / threads, parts[t]); });
  for (auto& w : workers) w.join();
  Stats st;
  for (const Stats& p : parts) {
    st.count += p.count, st.high_order += p.high_order, st.failures += p.failures;
    st.zero_bound += p.zero_bound;
    st.max_order_side = std::max(st.max_order_side, p.max_order_side);
    if (p.worst_ratio > st.worst_ratio) st.worst_ratio = p.worst_ratio, st.worst_query = p.worst_query;
    if (p.worst_negative < st.worst_negative) st.worst_negative = p.worst_negative, st.negative_query = p.negative_query;
    st.failed.insert(st.failed.end(), p.failed.begin(), p.failed.end());
    for (int k = 0; k < 3; ++k) st.seconds_by_order[k] += p.seconds_by_order[k];
    st.slowest.insert(st.slowest.end(), p.slowest.begin(), p.slowest.end());
  }
  std::sort(st.slowest.begin(), st.slowest.end(), std::greater<>());
  std::printf("seconds by order group: %.2f %.2f %.2f; %zu queries over 1 ms\n", st.seconds_by_order[0],
              st.seconds_by_order[1], st.seconds_by_order[2], st.slowest.size());
  for (std::size_t i = 0; i < std::min<std::size_t>(8, st.slowest.size()); ++i)
    std::printf("  %.3f s: %s\n", st.slowest[i].first, st.slowest[i].second.substr(0, 600).c_str());
  std::printf("property: %ld queries (%ld of total order > 320, highest order per side %ld), "
              "%ld with B = 0\n  worst L/B = %.17g at %s\n  most negative L/B (Φ, D ≥ 0) = %.3g%s%s\n",
              st.count, st.high_order, st.max_order_side, st.zero_bound, st.worst_ratio,
              st.worst_query.c_str(), st.worst_negative, st.negative_query.empty() ? "" : " at ",
              st.negative_query.c_str());
  EXPECT_EQ(st.count, total / threads * threads);
  EXPECT_EQ(st.max_order_side, 1024);
  EXPECT_EQ(st.failures, 0);
  for (const auto& f : st.failed) ADD_FAILURE() << f;
}

// The same property for the quadratures at a requested tolerance, on 2·10⁵ (graded) and 10⁵ (gk)
// queries of the same
// domain (orders to 1024, σt = 0 to H = 1e4, rays through the light, zero-length segments):
// finite always, and where mixed error ≤ TOL holds (L_true ∈ [0, B]) also
// -TOL·1e-3·B ≤ L ≤ (1 + 1.001·TOL)·B. The quadratures are calibrated and tested to total order
// 128 (tests/airlight/test_segments.cpp); above it this checks that they stay finite and
// bounded, not that they meet TOL. It found π/2 - atan(v_a) formed by subtraction for rays
// through the light (v_a ~ 1e13) on infinite segments without extinction: L/B = 1 + 8e-5.
TEST(Property, QuadraturesAreFiniteAndWithinTheirToleranceOfTheBound) {
  const Pools pools = make_pools();
  const char* env = std::getenv("HAZE_PROPERTY_QUERIES");
  const long total = env ? std::atol(env) / 5 : 200'000;
  for (const char* name : {"graded:1e-6", "gk:1e-6"}) {
    constexpr double tol = 1e-6;
    const long n = std::string(name) == "gk:1e-6" ? total / 2 : total;  // gk's estimate costs ~5× graded
    constexpr int threads = 2;
    Stats parts[threads];
    std::vector<std::thread> workers;
    for (int t = 0; t < threads; ++t)
      workers.emplace_back([&, t] { run(pools, 1977 + t, n / threads, parts[t], name, tol * 1e-3, 1.001 * tol); });
    for (auto& w : workers) w.join();
    long count = 0, failures = 0;
    double worst_negative = 0, seconds = 0;
    for (const Stats& p : parts) {
      count += p.count, failures += p.failures;
      worst_negative = std::min(worst_negative, p.worst_negative);
      for (double s : p.seconds_by_order) seconds += s;
      for (const auto& f : p.failed) ADD_FAILURE() << name << ": " << f;
    }
    std::printf("  %s: %ld queries in %.1f s, %ld outside the bounds, most negative L/B (Φ, D ≥ 0) %.3g\n", name,
                count, seconds, failures, worst_negative);
    EXPECT_EQ(count, n / threads * threads);
    EXPECT_EQ(failures, 0) << name;
  }
}

// Three queries the property test found (before the far-tail route of moments.cpp: mixed
// errors 2.3e-7, 2.5e-7 and 2.5e-9): segments starting ~1e7-1e8 h past the closest approach of
// a light 1e-9..4e-6 from the ray, H = 2e-6..3e-5, H·v_a = 450..690. Checked against the
// 1024-point Gauss-Legendre rule (gauss:1024, its own error below 1e-13 here).
TEST(Property, FarTailSegmentsMatchQuadrature) {
  struct Case {
    haze::Vec3 eye, dir, light, axis;
    double t0, t1, sigma_t;
    al::CosinePolynomial phase, distribution;
  };
  const Case cases[] = {
      {{0.13964303304242162, 0.0903959956514995, -0.11543465592978119},
       {-0.79693650728657894, 0.49530683365740036, 0.34577932830947067},
       {0.10572871630469738, 0.11147420065614815, -0.10071971756956599},
       {0.061575342437158148, -0.45165426544110487, 0.89006567269646053},
       0.43148551785241968, 0.55383679018617094, 575.31314639808556, al::phase::rayleigh(),
       al::CosinePolynomial() * 0.28488380070040165},
      {{-0.00078085752861449965, 0.0027131744796855964, 0.00064275537044354309},
       {0.31838695915612641, 0.89397326240338149, 0.31534354337320764},
       {-0.002062130130940185, -0.0008844059967808227, -0.00062626861112192935},
       {-0.31838695915612641, -0.89397326240338149, -0.31534354337320764},
       0.032574672163432024, inf, 7705.1038761825766, al::phase::rayleigh(), al::distribution::light_ball()},
      {{6.100135797213909, -45.645061273693734, -39.42136769818805},
       {-0.34050100045088982, 0.4257267053416483, 0.83834112451369625},
       {20.605489408863548, -63.781032489130446, -75.134719613990441},
       {0.27417446951763946, 0.91119487628496032, -0.30749350838148859},
       0, inf, 8.0817030682183404, al::phase::henyey_greenstein_tol(-0.65661350609669578, 0.0019677906463226183),
       al::CosinePolynomial() * 0.90750303179212144},
  };
  for (const Case& c : cases) {
    const al::RayLightGeometry g = al::ray_light_geometry(c.eye, c.dir, c.light, c.axis);
    auto closed = haze::methods::make_method("closed-form"), gauss = haze::methods::make_method("gauss:1024");
    closed->prepare(g, c.phase, c.distribution);
    gauss->prepare(g, c.phase, c.distribution);
    const double L = closed->evaluate(c.sigma_t, c.t0, c.t1), ref = gauss->evaluate(c.sigma_t, c.t0, c.t1);
    const double B = al::segment_bound(g, c.sigma_t, c.t0, c.t1, c.phase.max_abs(), c.distribution.max_abs());
    EXPECT_LE(std::abs(L - ref) / (std::abs(ref) + 1e-3 * B), 1e-12) << "L " << L << " ref " << ref;
  }
}

}  // namespace
