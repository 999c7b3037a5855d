// Segment integrals of every method against the mpmath stress tables in reference/
// (make_segment_reference.py). Mixed error as in conventions §3:
//   |L - L_ref| / (|L_ref| + 1e-3·B).
// closed-form is gated at 1e-12 for total order ≤ 12 and 1e-10 up to total order 32, never
// NaN/Inf, never below -1e-12·B. The tolerance-driven quadratures (graded:TOL, gk:TOL) are
// gated at their requested tolerance on every row (the tables are held out of the graded
// rule's calibration, tools/calibrate_graded.py). Other methods run on the same table without
// a gate; the worst error per order is printed for the study.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <fstream>
#include <limits>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "haze/airlight/closed_form.hpp"
#include "haze/airlight/moments.hpp"
#include "haze/airlight/cosine_polynomial.hpp"
#include "haze/airlight/method.hpp"
#include "haze/methods/registry.hpp"

namespace {

namespace al = haze::airlight;
using nlohmann::json;

struct Segment {
  std::string id;
  haze::Vec3 eye, dir, light, axis{0, 0, 1};
  double t0 = 0, t1 = std::numeric_limits<double>::infinity();
  double intensity = 1, sigma_s = 0, sigma_a = 0;
  al::CosinePolynomial phase = al::phase::isotropic();
  al::CosinePolynomial distribution = al::distribution::isotropic();
  double ref = 0, bound = 0;
  int order = 0;
};

haze::Vec3 vec(const json& j) { return {j[0].get<double>(), j[1].get<double>(), j[2].get<double>()}; }

al::CosinePolynomial polynomial(const json& j, bool is_phase) {
  if (j.is_string()) {
    const auto s = j.get<std::string>();
    if (s == "isotropic") return is_phase ? al::phase::isotropic() : al::distribution::isotropic();
    if (s == "rayleigh") return al::phase::rayleigh();
    throw std::runtime_error("unknown name " + s);
  }
  if (j.contains("legendre")) {
    const auto c = j["legendre"].get<std::vector<double>>();
    return is_phase ? al::phase::legendre(c) : al::distribution::legendre(c);
  }
  return al::CosinePolynomial::from_power(j["power"].get<std::vector<double>>());
}

std::vector<Segment> load(const std::string& name) {
  std::ifstream in(std::string(HAZE_TEST_DATA_DIR) + "/airlight/reference/" + name);
  std::vector<Segment> out;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    const json q = json::parse(line);
    Segment s;
    s.id = q.value("id", std::to_string(out.size()));
    s.eye = vec(q["eye"]);
    s.dir = vec(q["dir"]);  // normalised by ray_light_geometry, in double-double
    if (q.contains("t0")) s.t0 = q["t0"].get<double>();
    if (q.contains("t1") && !q["t1"].is_string()) s.t1 = q["t1"].get<double>();
    const json& l = q["light"];
    s.light = vec(l["position"]);
    if (l.contains("axis")) s.axis = haze::normalized(vec(l["axis"]));
    s.intensity = l.value("intensity", 1.0);
    if (l.contains("distribution")) s.distribution = polynomial(l["distribution"], false);
    const json& m = q["medium"];
    s.sigma_s = m["sigma_s"].get<double>();
    s.sigma_a = m.value("sigma_a", 0.0);
    if (m.contains("phase")) s.phase = polynomial(m["phase"], true);
    s.ref = q["L_ref"].get<double>();
    s.bound = q["B"].get<double>();
    s.order = s.phase.order() + s.distribution.order();
    out.push_back(std::move(s));
  }
  return out;
}

struct Stats {
  std::map<int, double> worst_by_order;
  double worst_negative = 0;  // most negative L/B
  int non_finite = 0;
};

// Runs `method` over the table; calls check(segment, L, mixed error) for each row.
template <class Check>
Stats run(const std::vector<Segment>& table, const std::string& method_name, Check check) {
  auto method = haze::methods::make_method(method_name);
  Stats st;
  for (const auto& s : table) {
    const auto g = al::ray_light_geometry(s.eye, s.dir, s.light, s.axis);
    method->prepare(g, s.phase, s.distribution);
    const double L = s.sigma_s * s.intensity * method->evaluate(s.sigma_s + s.sigma_a, s.t0, s.t1);
    if (!std::isfinite(L)) ++st.non_finite;
    // Equal values (including 0 = 0 where B = 0 too) have no error.
    const double err = L == s.ref ? 0.0 : std::abs(L - s.ref) / (std::abs(s.ref) + 1e-3 * s.bound);
    double& w = st.worst_by_order[s.order];
    w = std::max(w, std::isfinite(err) ? err : std::numeric_limits<double>::infinity());
    if (s.bound > 0) st.worst_negative = std::min(st.worst_negative, L / s.bound);
    check(s, L, err);
  }
  return st;
}

void print(const std::string& method, const Stats& st) {
  std::printf("  %s: non-finite %d, most negative L/B %.2e\n", method.c_str(), st.non_finite,
              st.worst_negative);
  for (const auto& [order, w] : st.worst_by_order)
    std::printf("    total order %3d  worst mixed error %.2e\n", order, w);
}

TEST(Segments, ClosedFormMeetsGatesOnStressTable) {
  const auto table = load("segments.jsonl");
  ASSERT_GT(table.size(), 500u) << "reference table missing or truncated";
  const Stats st = run(table, "closed-form", [](const Segment& s, double L, double err) {
    ASSERT_TRUE(std::isfinite(L)) << s.id;
    // Non-negative phase and light give a non-negative integral; some table rows use random
    // series that dip below zero, and there only the mixed error applies.
    if (s.phase.min_value() >= 0 && s.distribution.min_value() >= 0) {
      EXPECT_GE(L, -1e-12 * s.bound) << s.id;
    }
    const double gate = s.order <= 12 ? 1e-12 : 1e-10;
    EXPECT_LE(err, gate) << s.id << " order " << s.order << " L " << L << " ref " << s.ref;
  });
  print("closed-form", st);
}

// Issue "airlight at high order": light order 32-100 and phase order up to 64 at once (total up
// to 163), gated at mixed error 1e-9.
TEST(Segments, ClosedFormHighOrder) {
  const auto table = load("segments_high_order.jsonl");
  ASSERT_GE(table.size(), 150u) << "high-order reference table missing or truncated";
  std::map<std::string, double> worst_by_kind;  // by the id's category (spot64, phase64, ...)
  const Stats st = run(table, "closed-form", [&](const Segment& s, double L, double err) {
    ASSERT_TRUE(std::isfinite(L)) << s.id;
    if (s.phase.min_value() >= 0 && s.distribution.min_value() >= 0) {
      EXPECT_GE(L, -1e-12 * s.bound) << s.id;
    }
    EXPECT_LE(err, 1e-9) << s.id << " order " << s.order << " L " << L << " ref " << s.ref;
    double& w = worst_by_kind[s.id.substr(0, s.id.rfind('-'))];
    w = std::max(w, err);
  });
  double worst = 0;
  for (const auto& [order, w] : st.worst_by_order) worst = std::max(worst, w);
  std::printf("  closed-form, orders 32..163: worst mixed error %.2e over %zu segments\n", worst,
              table.size());
  for (const auto& [kind, w] : worst_by_kind) std::printf("    %-24s worst mixed error %.2e\n", kind.c_str(), w);
}

// The per-H cache of ClosedFormMethod::evaluate (trig_moment_sum: Olver's adjoint solution
// z = T^{-T} γ, kept per H for the γ of the last prepare()). Each reference segment is cut into
// four lit intervals, evaluated in three extinctions (the reference's and two others, as the
// renderer's colour channels) in an interleaved order that reuses and evicts cache entries;
// then the reference segment itself. Checks: every interval equals a fresh method's value (no
// cache) bit for bit, since every interval at an H, the first too, is summed through the same
// adjoint (a value must not depend on what was evaluated before it); the four intervals at the reference's σt add up to the reference
// (mixed error as the other tests); a prepare() with another light of the same order on the
// same geometry (the same H, N and pivots, whose adjoint solutions have been formed) does not
// reuse the old light's solution.
TEST(Segments, ClosedFormCachedIntervalsMatchFreshAndReference) {
  for (const char* name : {"segments_high_order.jsonl", "segments.jsonl"}) {
    const auto table = load(name);
    ASSERT_GT(table.size(), 100u);
    const bool high = std::string(name) == "segments_high_order.jsonl";
    al::ClosedFormMethod cached;
    int olver_hits = 0;
    double worst_fresh = 0, worst_ref = 0;
    for (std::size_t r = 0; r < table.size(); ++r) {
      const Segment& s = table[r];
      if (!(s.sigma_s + s.sigma_a > 0)) continue;
      const auto g = al::ray_light_geometry(s.eye, s.dir, s.light, s.axis);
      const double st = s.sigma_s + s.sigma_a;
      const double sig[3] = {st, 0.7 * st, 1.9 * st};
      const double len = std::isinf(s.t1) ? 4.0 : s.t1 - s.t0;
      const double cut[5] = {s.t0, s.t0 + 0.1 * len, s.t0 + 0.45 * len, s.t0 + 0.8 * len, s.t1};
      // A different light of the same order first (same geometry, hence the same H and N),
      // so that the real one must replace its γ.
      std::vector<double> decoy(s.distribution.order() + 1);
      for (std::size_t n = 0; n < decoy.size(); ++n) decoy[n] = 1.0 / (n + 1);
      cached.prepare(g, s.phase, al::distribution::legendre(decoy));
      for (double x : sig) {  // two intervals per H: the second solves the decoy's adjoint
        (void)cached.evaluate(x, cut[0], cut[2]);
        (void)cached.evaluate(x, cut[2], cut[4]);
      }
      cached.prepare(g, s.phase, s.distribution);
      al::ClosedFormMethod unit;  // Φ = D = 1: the bound's integral
      const std::vector<double> one{1.0};
      unit.prepare(g, al::CosinePolynomial::from_power(one), al::CosinePolynomial::from_power(one));
      double parts[4] = {0, 0, 0, 0};
      for (int pass = 0; pass < 2; ++pass)
        for (int i = 0; i < 4; ++i)
          for (int c = 0; c < 3; ++c) {
            const int j = pass == 0 ? i : 3 - i;  // forwards, then backwards
            const int ch = (c + i + pass) % 3;
            const double v = cached.evaluate(sig[ch], cut[j], cut[j + 1]);
            if (cached.last_route() == al::MomentRoute::olver && pass == 1) ++olver_hits;
            al::ClosedFormMethod fresh;
            fresh.prepare(g, s.phase, s.distribution);
            const double f = fresh.evaluate(sig[ch], cut[j], cut[j + 1]);
            // The fresh method solves this H's system anew; the cached one reuses the adjoint
            // of an earlier interval. The same value either way (the mixed error, with this
            // interval's own bound B = max|Φ| max|D| ∫ e^{-σt(t + d)}/d² dt, is printed).
            const double bound = s.phase.max_abs() * s.distribution.max_abs() *
                                 unit.evaluate(sig[ch], cut[j], cut[j + 1]);
            const double d = v == f ? 0.0 : std::abs(v - f) / (std::abs(f) + 1e-3 * bound);
            worst_fresh = std::max(worst_fresh, d);
            EXPECT_EQ(v, f) << s.id << " interval " << j << " sigma_t " << sig[ch];
            if (ch == 0 && pass == 1) parts[j] = v;
          }
      const double whole = s.sigma_s * s.intensity * cached.evaluate(st, s.t0, s.t1);
      const double sum = s.sigma_s * s.intensity * (parts[0] + parts[1] + parts[2] + parts[3]);
      for (double L : {whole, sum}) {
        const double err = L == s.ref ? 0.0 : std::abs(L - s.ref) / (std::abs(s.ref) + 1e-3 * s.bound);
        worst_ref = std::max(worst_ref, err);
        EXPECT_LE(err, high ? 1e-9 : (s.order <= 12 ? 1e-12 : 1e-10)) << s.id << " L " << L << " ref " << s.ref;
      }
    }
    std::printf("  %s: cached vs fresh worst %.2e, cached whole and sum of 4 intervals vs mpmath worst %.2e, "
                "%d cached Olver intervals\n", name, worst_fresh, worst_ref, olver_hits);
    EXPECT_GT(olver_hits, 50);
  }
}

// Olver's four stopping levels (moments.cpp: the ends' asymptotic series as the boundary
// value with sensitivity 1e-2 or 1e-4 for finite intervals and 1e-6 with a far end at
// infinity, the one-term estimate with 1e-12 otherwise): every level must be taken somewhere in the two
// tables, and each meets the tables' gates against mpmath on its own. The level an interval
// took is read from a fresh workspace's cache (exactly one level solved per interval).
TEST(Segments, ClosedFormOlverLevelsEachMeetTheGates) {
  constexpr int levels = 4;
  int count[levels] = {0, 0, 0, 0};
  double worst[levels] = {0, 0, 0, 0};
  for (const char* name : {"segments_high_order.jsonl", "segments.jsonl"}) {
    const auto table = load(name);
    ASSERT_GT(table.size(), 100u);
    const bool high = std::string(name) == "segments_high_order.jsonl";
    for (const Segment& s : table) {
      const double st = s.sigma_s + s.sigma_a;
      if (!(st > 0)) continue;
      const auto g = al::ray_light_geometry(s.eye, s.dir, s.light, s.axis);
      al::ClosedFormMethod method;
      method.prepare(g, s.phase, s.distribution);
      const auto& gamma = method.gamma();
      std::vector<std::complex<double>> scratch(gamma.size());
      al::MomentWorkspace ws;
      al::MomentRoute route;
      const al::SegmentEnds ends = al::segment_ends(g, st, s.t0, s.t1);
      const double sum = al::trig_moment_sum(ends, gamma, scratch, ws, route);
      if (route != al::MomentRoute::olver) continue;
      const int level = ws.olver_level();
      ASSERT_GE(level, 0) << s.id;
      const double L = s.sigma_s * s.intensity * std::exp(ends.log_prefactor) * sum;
      const double err = L == s.ref ? 0.0 : std::abs(L - s.ref) / (std::abs(s.ref) + 1e-3 * s.bound);
      EXPECT_LE(err, high ? 1e-9 : (s.order <= 12 ? 1e-12 : 1e-10)) << s.id << " level " << level;
      ++count[level];
      worst[level] = std::max(worst[level], err);
    }
  }
  for (int l = 0; l < levels; ++l) {
    std::printf("  Olver level %d: %d segments, worst mixed error %.2e\n", l, count[l], worst[l]);
    EXPECT_GT(count[l], 0) << "level " << l << " is not exercised by the tables";
  }
}

// σt = 0 exactly (the table sets σa = -σs to reach it through the same schema): the analytic
// route M_k = e^{ikθc} 2 sin(kΔθ/2)/k.
TEST(Segments, ClosedFormZeroExtinction) {
  const auto table = load("segments_sigma_t_zero.jsonl");
  ASSERT_GE(table.size(), 30u);
  const Stats st = run(table, "closed-form", [](const Segment& s, double L, double err) {
    ASSERT_TRUE(std::isfinite(L)) << s.id;
    EXPECT_LE(err, s.order <= 12 ? 1e-12 : 1e-10) << s.id << " L " << L << " ref " << s.ref;
  });
  print("closed-form, sigma_t = 0", st);
}

TEST(Segments, PaperMethodRunsWithoutGate) {
  // Every 16th row: the paper's formula is slow where it is also useless (large H·v), and this
  // test only reports its errors and checks finiteness.
  std::vector<Segment> table;
  const auto all = load("segments.jsonl");
  for (std::size_t i = 0; i < all.size(); i += 16) table.push_back(all[i]);
  ASSERT_GT(table.size(), 30u);
  std::unique_ptr<al::SegmentMethod> probe;
  try {
    probe = haze::methods::make_method("paper");
  } catch (const std::invalid_argument&) {
    GTEST_SKIP() << "paper method not built";
  }
  const Stats st = run(table, "paper", [](const Segment& s, double L, double) {
    ASSERT_TRUE(std::isfinite(L)) << s.id;  // finite always, accurate or not
  });
  print("paper", st);
}

// Every row of both tables (and of the σt = 0 table) within the requested tolerance, for the
// closed form with its shortcuts (a-priori bounds), the graded rule (a-priori node counts),
// adaptive Gauss–Kronrod (error estimate) and auto (the cheaper of closed form and graded per
// segment), at the four tolerances the study sweeps.
TEST(Segments, EveryToleranceIsMetOnEveryRow) {
  std::vector<Segment> table = load("segments.jsonl");
  for (const char* name : {"segments_high_order.jsonl", "segments_sigma_t_zero.jsonl"}) {
    const auto more = load(name);
    table.insert(table.end(), more.begin(), more.end());
  }
  ASSERT_GE(table.size(), 1300u);
  for (const char* family : {"closed-form", "graded", "gk", "auto"})
    for (const char* tol : {"1e-3", "1e-6", "1e-9", "1e-12"}) {
      const std::string name = std::string(family) + ":" + tol;
      const double gate = std::stod(tol);
      double worst = 0;
      std::string worst_id;
      const Stats st = run(table, name, [&](const Segment& s, double L, double err) {
        ASSERT_TRUE(std::isfinite(L)) << name << " " << s.id;
        EXPECT_LE(err, gate) << name << " " << s.id << " L " << L << " ref " << s.ref;
        if (err > worst) {
          worst = err;
          worst_id = s.id;
        }
      });
      EXPECT_EQ(st.non_finite, 0) << name;
      std::printf("  %-10s worst mixed error %.2e (%s), most negative L/B %.2e\n", name.c_str(), worst,
                  worst_id.c_str(), st.worst_negative);
    }
}

TEST(Segments, QuadratureNamesAndParameters) {
  EXPECT_EQ(haze::methods::make_method("graded:1e-6")->name(), "graded:1e-06");
  EXPECT_EQ(haze::methods::make_method("gk:0.001")->name(), "gk:0.001");
  EXPECT_EQ(haze::methods::make_method("graded-m:2/3/4")->name(), "graded-m:2/3/4");
  for (const char* bad : {"graded:0", "graded:1", "graded:", "gk:1e-15", "gk:abc", "graded-m:0.05", "graded-m:2/x/4"})
    EXPECT_THROW(haze::methods::make_method(bad), std::invalid_argument) << bad;
  try {
    haze::methods::make_method("gk:1");
    ADD_FAILURE() << "gk:1 accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()), "method 'gk:1': the tolerance after ':' must be a number in [1e-14, 0.1], got '1'");
  }
}

}  // namespace

namespace {

// closed-form:TOL drops the trigonometric terms its bound allows: with a Henyey–Greenstein
// phase of order 60 (coefficients falling like g^n) and a smooth light, fewer terms at a
// looser tolerance, none dropped at full precision, and the value within the tolerance of the
// full-precision one (mixed error against the bound B of conventions §3) on rays that take
// every route: short, forward, Olver and the far tail.
TEST(Segments, ClosedFormToleranceDropsTermsWithinItsBound) {
  namespace al = haze::airlight;
  const al::CosinePolynomial phase = al::phase::henyey_greenstein(0.6, 60);
  const std::vector<double> light_c{1.0, 0.8, 0.3, 0.05};
  const al::CosinePolynomial light = al::CosinePolynomial::from_legendre(light_c);
  const double max_phase = phase.max_abs(), max_light = light.max_abs();
  struct Case {
    haze::Vec3 eye, dir, pos;
    double sigma_t, t0, t1;
  };
  const double inf = std::numeric_limits<double>::infinity();
  const Case cases[] = {
      {{0, 0, 0}, {1, 0, 0}, {5, 1, 0}, 0.3, 0.0, 10.0},     // forward / Olver
      {{0, 0, 0}, {1, 0, 0}, {5, 1, 0}, 0.02, 0.0, inf},     // thin, to infinity
      {{0, 0, 0}, {1, 0, 0}, {5, 0.2, 0}, 4.0, 4.9, 4.95},   // short, near the light
      {{0, 0, 0}, {1, 0, 0}, {0, 1e-2, 0}, 0.5, 30.0, inf},  // far tail: H < 1, H v_a > 100
      {{0, 0, 0}, {0.6, 0.8, 0}, {1, 3, 2}, 2.0, 0.5, 7.0},
  };
  al::ClosedFormMethod full;
  int dropped_at_1e3 = 0;
  for (const Case& c : cases) {
    const al::RayLightGeometry g = al::ray_light_geometry(c.eye, c.dir, c.pos, haze::Vec3{0, 0, 1});
    full.prepare(g, phase, light);
    const double exact = full.evaluate(c.sigma_t, c.t0, c.t1);
    EXPECT_EQ(full.total_order(), 63);
    const double B = al::segment_bound(g, c.sigma_t, c.t0, c.t1, max_phase, max_light);
    ASSERT_GT(B, 0);
    int previous = 64;
    for (double tol : {1e-12, 1e-9, 1e-6, 1e-3}) {
      al::ClosedFormMethod m(tol);
      m.prepare(g, phase, light);
      const double L = m.evaluate(c.sigma_t, c.t0, c.t1);
      EXPECT_TRUE(std::isfinite(L));
      EXPECT_LE(std::abs(L - exact) / (std::abs(exact) + 1e-3 * B), tol) << tol;
      EXPECT_LE(m.total_order(), previous) << tol;  // looser: never more terms
      previous = m.total_order();
    }
    if (previous < 63) ++dropped_at_1e3;
  }
  EXPECT_GE(dropped_at_1e3, 3);  // g^n: the terms fall fast enough to drop on most rays
  EXPECT_EQ(haze::methods::make_method("closed-form:1e-6")->name(), "closed-form:1e-06");
  EXPECT_THROW(haze::methods::make_method("closed-form:0"), std::invalid_argument);
}

}  // namespace
