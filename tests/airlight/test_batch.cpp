// The batched (SIMD) closed form against the scalar path and the mpmath references.
//
//  - S_1 = e^z E_1(z): batched vs the 30-digit table (gate 1e-14 relative, as the scalar test)
//    and vs expint_e1_scaled on a grid dense around the region boundaries (gate 5e-15).
//  - Segments: on every row of the committed stress tables, the batch holds the row's segment
//    together with other extinctions and sub-intervals of the same ray (so that lanes on
//    different routes share a vector). The row's own lane is gated against the reference with
//    the scalar path's gates. Every lane is compared with the scalar evaluate() and must agree
//    to 1e-14 mixed error; the share that is bit for bit equal is printed (all, by design: the
//    scalar path uses the kernels' elementary functions and their operation order, including
//    Olver's adjoint route, and the library is compiled without FMA contraction; see
//    expint_detail.hpp). Random rays, orders 0-64 and batch sizes 1-19 add the cases the
//    tables do not have. The tests count the lanes the kernels evaluated themselves and require
//    most of them to be vectorised, so that a fall-back to scalar code cannot pass them
//    trivially.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <complex>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <hwy/targets.h>
#include <nlohmann/json.hpp>

#include "haze/airlight/batch.hpp"
#include "haze/airlight/closed_form.hpp"
#include "haze/airlight/cosine_polynomial.hpp"
#include "haze/airlight/expint.hpp"
#include "haze/airlight/method.hpp"
#include "haze/airlight/piecewise.hpp"

namespace {

namespace al = haze::airlight;
using nlohmann::json;
constexpr double inf = std::numeric_limits<double>::infinity();

double rel(std::complex<double> a, std::complex<double> b) { return std::abs(a - b) / std::abs(b); }

TEST(Batch, E1ScaledAgainstMpmathTable) {
  std::ifstream in(std::string(HAZE_TEST_DATA_DIR) + "/airlight/expint_reference/e1_scaled.csv");
  ASSERT_TRUE(in) << "e1_scaled.csv missing";
  std::string line;
  std::getline(in, line);  // header
  std::vector<double> re, im;
  std::vector<std::complex<double>> ref;
  while (std::getline(in, line)) {
    std::istringstream s(line);
    double v[4];
    char comma;
    s >> v[0] >> comma >> v[1] >> comma >> v[2] >> comma >> v[3];
    re.push_back(v[0]);
    im.push_back(v[1]);
    ref.emplace_back(v[2], v[3]);
  }
  ASSERT_GT(re.size(), 4000u);
  std::vector<double> ore(re.size()), oim(re.size());
  al::expint_e1_scaled_batch(re.data(), im.data(), ore.data(), oim.data(), re.size());
  double worst = 0;
  for (std::size_t i = 0; i < re.size(); ++i) {
    const double e = rel({ore[i], oim[i]}, ref[i]);
    worst = std::max(worst, e);
    EXPECT_LE(e, 1e-14) << "z = " << re[i] << " " << im[i];
  }
  std::printf("  batched S_1 vs mpmath over %zu points: worst relative error %.2e\n", re.size(), worst);
}

TEST(Batch, E1ScaledMatchesScalarAcrossRegions) {
  // Radii dense around the series (1, |z| + Re z = 1.8), Taylor (5.8) and fraction boundaries,
  // every argument in [-π/2, π/2], in an order that mixes regions within each vector.
  std::vector<double> re, im;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> uni(0, 1);
  for (int i = 0; i < 20000; ++i) {
    const double r = i % 3 == 0 ? std::pow(10.0, -8 + 14 * uni(rng)) : 0.5 + 7 * uni(rng);
    const double a = (uni(rng) - 0.5) * M_PI;
    re.push_back(std::max(0.0, r * std::cos(a)));
    im.push_back(r * std::sin(a));
  }
  std::vector<double> ore(re.size()), oim(re.size());
  al::expint_e1_scaled_batch(re.data(), im.data(), ore.data(), oim.data(), re.size());
  double worst = 0;
  for (std::size_t i = 0; i < re.size(); ++i) {
    const auto s = al::expint_e1_scaled({re[i], im[i]});
    const double e = rel({ore[i], oim[i]}, s);
    worst = std::max(worst, e);
    EXPECT_LE(e, 5e-15) << "z = " << re[i] << " " << im[i];
  }
  std::printf("  batched vs scalar S_1 over %zu points: worst relative difference %.2e\n", re.size(), worst);
}

struct Row {
  haze::Vec3 eye, dir, light, axis{0, 0, 1};
  double t0 = 0, t1 = inf, sigma_s = 0, sigma_t = 0, intensity = 1, ref = 0, bound = 0;
  al::CosinePolynomial phase = al::phase::isotropic();
  al::CosinePolynomial distribution = al::distribution::isotropic();
  int order = 0;
  std::string id;
};

haze::Vec3 vec(const json& j) { return {j[0].get<double>(), j[1].get<double>(), j[2].get<double>()}; }

// A direction uniform on the sphere (two uniforms from rng, in this order).
haze::Vec3 random_unit(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> uni(0, 1);
  const double z = 2 * uni(rng) - 1, p = 2 * M_PI * uni(rng), r = std::sqrt(1 - z * z);
  return haze::Vec3{r * std::cos(p), r * std::sin(p), z};
}

al::CosinePolynomial polynomial(const json& j, bool is_phase) {
  if (j.is_string()) {
    const auto s = j.get<std::string>();
    if (s == "rayleigh") return al::phase::rayleigh();
    return is_phase ? al::phase::isotropic() : al::distribution::isotropic();
  }
  if (j.contains("legendre")) {
    const auto c = j["legendre"].get<std::vector<double>>();
    return is_phase ? al::phase::legendre(c) : al::distribution::legendre(c);
  }
  return al::CosinePolynomial::from_power(j["power"].get<std::vector<double>>());
}

std::vector<Row> load(const std::string& name) {
  std::ifstream in(std::string(HAZE_TEST_DATA_DIR) + "/airlight/reference/" + name);
  std::vector<Row> out;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    const json q = json::parse(line);
    Row r;
    r.id = q.value("id", "");
    r.eye = vec(q["eye"]);
    r.dir = vec(q["dir"]);
    if (q.contains("t0")) r.t0 = q["t0"].get<double>();
    if (q.contains("t1") && !q["t1"].is_string()) r.t1 = q["t1"].get<double>();
    const json& l = q["light"];
    r.light = vec(l["position"]);
    if (l.contains("axis")) r.axis = haze::normalized(vec(l["axis"]));
    r.intensity = l.value("intensity", 1.0);
    if (l.contains("distribution")) r.distribution = polynomial(l["distribution"], false);
    const json& m = q["medium"];
    r.sigma_s = m["sigma_s"].get<double>();
    r.sigma_t = r.sigma_s + m.value("sigma_a", 0.0);
    if (m.contains("phase")) r.phase = polynomial(m["phase"], true);
    r.ref = q["L_ref"].get<double>();
    r.bound = q["B"].get<double>();
    r.order = r.phase.order() + r.distribution.order();
    out.push_back(std::move(r));
  }
  return out;
}

// Runs lanes through the kernel directly (to count the vectorised lanes) and through
// ClosedFormMethod::evaluate_batch, and compares both with evaluate().
struct Comparison {
  double worst = 0;             // batched vs scalar, mixed error
  std::size_t lanes = 0, vectorised = 0, identical = 0;
};

void compare_lanes(al::ClosedFormMethod& method, const al::RayLightGeometry& g,
                   const std::vector<double>& sig, const std::vector<double>& t0,
                   const std::vector<double>& t1, double max_phase, double max_light,
                   Comparison& c, std::vector<double>* batched_out = nullptr) {
  const std::size_t n = sig.size();
  std::vector<double> out(n), direct(n);
  method.evaluate_batch(std::span<const double>(sig), t0, t1, out);
  // The kernel alone, to see which lanes it evaluated.
  std::vector<double> gre, gim;
  for (const auto& x : method.gamma()) {
    gre.push_back(x.real());
    gim.push_back(x.imag());
  }
  const al::BatchRay ray{g.h, g.x_h, g.x_h_lo, std::log(g.h), method.total_order(), gre.data(), gim.data()};
  std::vector<unsigned char> flag(n);
  al::BatchScratch scratch;
  al::closed_form_batch(ray, sig.data(), t0.data(), t1.data(), n, direct.data(), flag.data(), scratch);
  for (std::size_t i = 0; i < n; ++i) {
    const double s = method.evaluate(sig[i], t0[i], t1[i]);
    const double b = al::segment_bound(g, sig[i], t0[i], t1[i], max_phase, max_light);
    ASSERT_TRUE(std::isfinite(out[i])) << "lane " << i;
    // Mixed error, with an absolute floor at the subnormal range (where values carry fewer
    // digits whichever path computes them).
    const double scale = std::abs(s) + 1e-3 * b + 1e-300;
    const double e = out[i] == s ? 0.0 : std::abs(out[i] - s) / scale;
    if (out[i] == s) ++c.identical;
    EXPECT_LE(e, 1e-14) << "lane " << i << " sigma_t " << sig[i] << " t " << t0[i] << " " << t1[i]
                        << " scalar " << s << " batched " << out[i] << " order " << method.total_order()
                        << " route " << static_cast<int>(method.last_route()) << " h " << g.h;
    c.worst = std::max(c.worst, e);
    ++c.lanes;
    if (!flag[i]) {
      ++c.vectorised;
      EXPECT_EQ(direct[i], out[i]) << "lane " << i;
    }
  }
  if (batched_out) *batched_out = out;
}

double max_abs(const al::CosinePolynomial& p) { return p.max_abs(); }

void run_table(const std::string& name, double gate_low, double gate_high, std::size_t min_rows,
               bool vectorised_routes = true, std::size_t row_step = 1) {
  std::vector<Row> table;
  {
    const auto all = load(name);
    for (std::size_t i = 0; i < all.size(); i += row_step) table.push_back(all[i]);
  }
  ASSERT_GE(table.size(), min_rows / row_step) << name << " missing or truncated";
  al::ClosedFormMethod method;
  Comparison c;
  double worst_ref = 0;
  for (const auto& r : table) {
    const auto g = al::ray_light_geometry(r.eye, r.dir, r.light, r.axis);
    method.prepare(g, r.phase, r.distribution);
    // Lane 0: the row itself; then other extinctions of the same segment and pieces of it.
    std::vector<double> sig{r.sigma_t}, t0{r.t0}, t1{r.t1};
    const double tm = std::isinf(r.t1) ? r.t0 + 1 + 3 * r.t0 : 0.5 * (r.t0 + r.t1);
    for (double f : {0.5, 1.7, 0.0, 3.0}) {
      sig.push_back(r.sigma_t * f);
      t0.push_back(r.t0);
      t1.push_back(r.t1);
    }
    for (double f : {1.0, 0.3}) {
      sig.insert(sig.end(), {r.sigma_t * f, r.sigma_t * f});
      t0.insert(t0.end(), {r.t0, tm});
      t1.insert(t1.end(), {tm, r.t1});
    }
    std::vector<double> out;
    compare_lanes(method, g, sig, t0, t1, max_abs(r.phase), max_abs(r.distribution), c, &out);
    const double L = r.sigma_s * r.intensity * out[0];
    const double err = L == r.ref ? 0.0 : std::abs(L - r.ref) / (std::abs(r.ref) + 1e-3 * r.bound);
    worst_ref = std::max(worst_ref, err);
    EXPECT_LE(err, r.order <= 12 ? gate_low : gate_high) << r.id << " order " << r.order;
  }
  std::printf("  %s: %zu rows, %zu lanes (%zu vectorised): batched vs scalar worst %.2e "
              "(%zu lanes bit for bit equal), batched vs mpmath worst %.2e\n",
              name.c_str(), table.size(), c.lanes, c.vectorised, c.worst, c.identical, worst_ref);
  if (vectorised_routes) {
    EXPECT_GE(c.vectorised, c.lanes / 2) << "most lanes must run in the vector kernels";
  }
}

TEST(Batch, SegmentsStressTable) { run_table("segments.jsonl", 1e-12, 1e-10, 500); }
TEST(Batch, SegmentsHighOrderTable) { run_table("segments_high_order.jsonl", 1e-9, 1e-9, 150); }
// σt = 0 is one of the routes left to the scalar code: every lane is flagged.
TEST(Batch, SegmentsZeroExtinctionTable) { run_table("segments_sigma_t_zero.jsonl", 1e-12, 1e-10, 30, false); }

// The same binary on every instruction set Highway compiled and this CPU supports (AVX-512,
// AVX2, SSE4, ...): every 8th row of the stress table, 9 lanes per batch.
TEST(Batch, EveryCompiledTarget) {
  const auto targets = hwy::SupportedAndGeneratedTargets();
  ASSERT_FALSE(targets.empty());
  for (const auto target : targets) {
    hwy::SetSupportedTargetsForTest(target);
    std::printf("  target %s, %zu lanes:\n", hwy::TargetName(target), al::batch_lanes());
    run_table("segments.jsonl", 1e-12, 1e-10, 500, true, 8);
  }
  hwy::SetSupportedTargetsForTest(0);
}

TEST(Batch, RandomRaysOrdersAndBatchSizes) {
  std::mt19937_64 rng(2026);
  std::uniform_real_distribution<double> uni(0, 1);
  auto unit = [&] { return random_unit(rng); };
  al::ClosedFormMethod method;
  Comparison c;
  const int orders[] = {0, 1, 2, 4, 10, 12, 24, 64};
  for (int trial = 0; trial < 320; ++trial) {
    const int light_order = orders[trial % 8];
    std::vector<double> b(light_order + 1);
    for (int k = 0; k <= light_order; ++k) b[k] = (2 * k + 1) * std::pow(0.8, k) * (uni(rng) + 0.5);
    const auto light = al::distribution::legendre(b);
    const auto phase = trial % 3 == 0 ? al::phase::rayleigh() : al::phase::isotropic();
    // Light 1e-6 to 30 units from the ray, the eye anywhere along it.
    const haze::Vec3 dir = unit();
    const double h = std::pow(10.0, -6 + 7.5 * uni(rng));
    haze::Vec3 perp = unit();
    perp = haze::normalized(perp - haze::dot(perp, dir) * dir);
    const double along = 40 * uni(rng) - 10;
    const haze::Vec3 eye{0, 0, 0};
    const haze::Vec3 lpos = eye + along * dir + h * perp;
    const auto g = al::ray_light_geometry(eye, dir, lpos, unit());
    method.prepare(g, phase, light);
    const int n = 1 + static_cast<int>(uni(rng) * 19);
    std::vector<double> sig, t0, t1;
    for (int i = 0; i < n; ++i) {
      const double u = uni(rng);
      sig.push_back(u < 0.05 ? 0.0 : std::pow(10.0, -4 + 5.5 * uni(rng)));
      const double a = u < 0.5 ? 0.0 : 30 * uni(rng);
      const double kind = uni(rng);
      const double len = kind < 0.2 ? 1e-6 * (1 + uni(rng)) : kind < 0.35 ? inf : 50 * uni(rng);
      t0.push_back(a);
      t1.push_back(a + len);
    }
    compare_lanes(method, g, sig, t0, t1, max_abs(phase), max_abs(light), c);
  }
  std::printf("  random rays: %zu lanes (%zu vectorised), batched vs scalar worst mixed %.2e "
              "(%zu bit for bit equal)\n",
              c.lanes, c.vectorised, c.worst, c.identical);
  EXPECT_GE(c.vectorised, c.lanes / 2);
}

// PiecewiseMethod (what the renderer holds): plain polynomials go through the SIMD batch,
// compact spots through evaluate(); both equal to the per-lane evaluate().
TEST(Batch, PiecewiseMethodForwardsToTheBatch) {
  const al::PiecewiseCosine plain = al::distribution::spot(4);
  const al::PiecewiseCosine cone = al::distribution::compact_spot(4, std::cos(0.3));
  const al::PiecewiseCosine phase = al::phase::rayleigh();
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> uni(0, 1);
  for (const auto* light : {&plain, &cone}) {
    al::PiecewiseMethod batched, single;
    double worst = 0;
    for (int trial = 0; trial < 200; ++trial) {
      const haze::Vec3 eye{0, 0, 0}, dir = haze::normalized(haze::Vec3{uni(rng) - 0.5, uni(rng) - 0.5, 1});
      const haze::Vec3 lpos{4 * uni(rng) - 2, 4 * uni(rng) - 2, 2 + 8 * uni(rng)};
      const auto g = al::ray_light_geometry(eye, dir, lpos, haze::normalized(haze::Vec3{0, 0.2, -1}));
      batched.prepare(g, phase, *light);
      single.prepare(g, phase, *light);
      std::vector<double> sig, t0, t1, out;
      for (int j = 0; j < 2; ++j)
        for (double st : {0.05, 0.1, 0.2}) {
          sig.push_back(st);
          t0.push_back(6 * j);
          t1.push_back(6 * j + 1 + 5 * uni(rng));
        }
      out.resize(sig.size());
      batched.evaluate_batch(sig, t0, t1, out);
      for (std::size_t i = 0; i < sig.size(); ++i) {
        const double s = single.evaluate(sig[i], t0[i], t1[i]);
        const double b = al::segment_bound(g, sig[i], t0[i], t1[i], phase.max_abs(), light->max_abs());
        const double e = std::abs(out[i] - s) / (std::abs(s) + 1e-3 * b + 1e-300);
        worst = std::max(worst, e);
        EXPECT_LE(e, 1e-14) << "trial " << trial << " lane " << i;
        if (light == &cone) {
          EXPECT_EQ(out[i], s);  // compact: the same evaluate() calls
        }
      }
    }
    std::printf("  PiecewiseMethod %s: batched vs evaluate worst mixed %.2e\n",
                light == &plain ? "plain spot" : "compact cone", worst);
  }
}

// Extreme but valid inputs: extinctions from 1e-300 to 1e12, segments far along the ray, the
// light on the ray's line (h at its floor) and almost on it; finite, and equal to scalar.
TEST(Batch, ExtremeInputsStayFinite) {
  al::ClosedFormMethod method;
  Comparison c;
  const auto phase = al::phase::rayleigh();
  const auto light = al::distribution::spot(10);
  for (double offset : {0.0, 1e-9, 1e-3, 1.0, 1e4}) {
    const haze::Vec3 eye{0, 0, 0}, dir{0, 0, 1};
    const auto g = al::ray_light_geometry(eye, dir, haze::Vec3{offset, 0, 5}, haze::Vec3{0, 0.6, -0.8});
    method.prepare(g, phase, light);
    std::vector<double> sig, t0, t1;
    for (double st : {1e-300, 1e-20, 1e-6, 1.0, 1e3, 1e6, 1e12})
      for (auto [a, b] : {std::pair{0.0, 4.0}, std::pair{4.0, 6.0}, std::pair{5.0, inf}, std::pair{1e8, 1e9},
                          std::pair{4.999999, 5.000001}}) {
        sig.push_back(st);
        t0.push_back(a);
        t1.push_back(b);
      }
    compare_lanes(method, g, sig, t0, t1, phase.max_abs(), light.max_abs(), c);
  }
  std::printf("  extreme inputs: %zu lanes (%zu vectorised), batched vs scalar worst mixed %.2e\n", c.lanes,
              c.vectorised, c.worst);
}

}  // namespace

// ClosedFormRayBatch (the renderer's block path): lanes of up to 40 rays of one light in one
// call, against each ray's own ClosedFormMethod::evaluate_batch. Each lane runs the kernel's
// arithmetic on its own values, so the two agree to rounding differences between the 4-lane
// (AVX2) and 8-lane kernels only: required within 1e-14 of the segment bound on every lane,
// and the cross-ray values finite.
TEST(Batch, LanesOfManyRaysMatchEachRaysOwnBatch) {
  std::mt19937_64 rng(77);
  std::uniform_real_distribution<double> uni(0, 1);
  auto unit = [&] { return random_unit(rng); };
  al::ClosedFormMethod own;
  al::ClosedFormRayBatch batch;
  std::size_t lanes = 0, exact = 0;
  double worst = 0;
  for (int trial = 0; trial < 60; ++trial) {
    const int light_order = std::array{0, 2, 4, 10, 24, 64}[trial % 6];
    std::vector<double> b(light_order + 1);
    for (int k = 0; k <= light_order; ++k) b[k] = (2 * k + 1) * std::pow(0.8, k) * (uni(rng) + 0.5);
    const auto light = al::distribution::legendre(b);
    const auto phase = trial % 2 ? al::phase::rayleigh() : al::phase::isotropic();
    const haze::Vec3 lpos{10 * uni(rng) - 5, 10 * uni(rng) - 5, 10 * uni(rng) - 5};
    const haze::Vec3 axis = unit();
    const int rays = 1 + static_cast<int>(uni(rng) * 40);
    batch.clear();
    struct Lane { al::RayLightGeometry g; double sig, t0, t1; };
    std::vector<Lane> expected_in;
    for (int r = 0; r < rays; ++r) {
      const haze::Vec3 eye{4 * uni(rng) - 2, 4 * uni(rng) - 2, 4 * uni(rng) - 2};
      const auto g = al::ray_light_geometry(eye, unit(), lpos, axis);
      const int id = batch.add_ray(g, phase, light);
      const int n = 1 + static_cast<int>(uni(rng) * 3);
      for (const double sig : {0.0, 0.05, 0.3 * uni(rng), 2.0 * uni(rng)})  // σt = 0: scalar route
        for (int i = 0; i < n; ++i) {
          const double a = 20 * uni(rng), len = uni(rng) < 0.2 ? inf : 20 * uni(rng);
          batch.add_lane(id, sig, a, a + len);
          expected_in.push_back({g, sig, a, a + len});
        }
    }
    const std::span<const double> got = batch.evaluate();
    ASSERT_EQ(got.size(), expected_in.size());
    for (std::size_t i = 0; i < got.size(); ++i) {
      const Lane& l = expected_in[i];
      own.prepare(l.g, phase, light);
      double want = 0;
      own.evaluate_batch(std::span<const double>(&l.sig, 1), std::span<const double>(&l.t0, 1),
                         std::span<const double>(&l.t1, 1), std::span<double>(&want, 1));
      ASSERT_TRUE(std::isfinite(got[i]));
      const double bound = al::segment_bound(l.g, l.sig, l.t0, l.t1, max_abs(phase), max_abs(light));
      const double e = bound > 0 ? std::abs(got[i] - want) / bound : std::abs(got[i] - want);
      worst = std::max(worst, e);
      exact += got[i] == want;
      ++lanes;
      EXPECT_LE(e, 1e-14) << "trial " << trial << " lane " << i << ": " << got[i] << " vs " << want;
    }
  }
  std::printf("  cross-ray batch: %zu lanes, %zu bit for bit equal to their own ray's batch, worst %.2e of B\n",
              lanes, exact, worst);
}
