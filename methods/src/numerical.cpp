// Numerical segment methods: Gauss–Legendre and midpoint rules in θ, ray marching in t,
// Monte Carlo with equiangular, distance and MIS sampling (declarations in numerical.hpp).
//
// Variables (closed_form.cpp step 1): u = (t - x_h)/h = tan θ, d = h/cos θ, dt/d² = dθ/h,
// μ = -sin θ, ς = d_el sin θ + d_c cos θ, and the optical path eye → x(t) → light is
//   t + d = x_h + h (1 + sin θ)/cos θ,
// formed as x_h + h cos θ/(1 - sin θ) for sin θ < 0 (no cancellation toward θ = -π/2).
// An angle θ inside [θa, θb] is built from the nearer end: π/2 - θ = (π/2 - θb) + (1-f)(θb-θa)
// for θ ≥ 0 and π/2 + θ = (π/2 + θa) + f (θb-θa) for θ < 0, with π/2 ∓ θ = atan2(1, ±u), so
// cos θ keeps full relative precision on rays passing close to the light.
#include "haze/methods/numerical.hpp"

#include "haze/airlight/gauss_legendre.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>

namespace haze::methods {

using namespace haze::airlight;  // the integrand's types and special functions

namespace {

constexpr double inf = std::numeric_limits<double>::infinity();

// The θ interval of a segment, with both ends also kept as distances from ±π/2.
struct AngleInterval {
  double theta_a = 0, theta_b = 0;
  double width = 0;  // θb - θa, formed without cancellation
  double p_b = 0;    // π/2 - θb = atan2(1, u_b)
  double q_a = 0;    // π/2 + θa = atan2(1, -u_a)
};

AngleInterval angle_interval(const RayLightGeometry& g, double t0, double t1) {
  const double ua = ray_light_u(g, t0);
  const double ub = std::isinf(t1) ? inf : ray_light_u(g, t1);
  AngleInterval a;
  a.theta_a = std::atan(ua);
  a.theta_b = std::isinf(ub) ? M_PI / 2 : std::atan(ub);
  const double p_a = std::atan2(1.0, ua);
  a.p_b = std::atan2(1.0, ub);
  a.q_a = std::atan2(1.0, -ua);
  const double q_b = std::atan2(1.0, -ub);
  if (ua >= 0)
    a.width = p_a - a.p_b;
  else if (ub <= 0)
    a.width = q_b - a.q_a;
  else
    a.width = a.theta_b - a.theta_a;
  a.width = std::max(a.width, 0.0);
  return a;
}

struct SinCos {
  double s, c;
};

// sin θ, cos θ at θ = θa + f·width, with g = 1 - f given separately (precise near f = 1).
SinCos angle_at(const AngleInterval& a, double f, double g) {
  const double theta = a.theta_a + f * a.width;
  if (theta >= 0) {
    const double delta = a.p_b + g * a.width;  // π/2 - θ
    return {std::cos(delta), std::sin(delta)};
  }
  const double eps = a.q_a + f * a.width;  // π/2 + θ
  return {-std::cos(eps), std::sin(eps)};
}

// splitmix64, seeded from the bits of the inputs: reproducible per call.
struct SplitMix {
  std::uint64_t s;
  std::uint64_t next() {
    std::uint64_t z = (s += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  // Uniform in [0, 1).
  double uniform() { return (next() >> 11) * 0x1.0p-53; }
  void mix(double v) {
    s ^= std::bit_cast<std::uint64_t>(v);
    next();
  }
};

class NumericalMethod : public MonteCarloMethod {
 public:
  NumericalMethod(NumericalKind kind, int n) : m_kind(kind), m_n(std::max(n, 1)) {
    if (kind == NumericalKind::gauss) gauss_legendre_rule(m_n, m_nodes, m_weights);
  }

  std::string name() const override {
    const char* base = "";
    switch (m_kind) {
      case NumericalKind::gauss: base = "gauss"; break;
      case NumericalKind::raymarch: base = "raymarch"; break;
      case NumericalKind::raymarch_angle: base = "raymarch-angle"; break;
      case NumericalKind::mc_equiangular: base = "mc-equiangular"; break;
      case NumericalKind::mc_distance: base = "mc-distance"; break;
      case NumericalKind::mc_mis: base = "mc-mis"; break;
    }
    return std::string(base) + ":" + std::to_string(m_n);
  }

  void prepare(const RayLightGeometry& geometry, const CosinePolynomial& phase,
               const CosinePolynomial& distribution) override {
    m_g = geometry;
    m_phase = &phase;
    m_dist = &distribution;
  }

  double standard_error() const override { return m_stderr; }

  double evaluate(double sigma_t, double t0, double t1) override {
    m_stderr = 0;
    if (!(t1 > t0) || m_phase == nullptr || !(sigma_t >= 0)) return 0;
    double r = 0;
    switch (m_kind) {
      case NumericalKind::gauss: r = gauss(sigma_t, t0, t1); break;
      case NumericalKind::raymarch: r = raymarch(sigma_t, t0, t1); break;
      case NumericalKind::raymarch_angle: r = raymarch_angle(sigma_t, t0, t1); break;
      case NumericalKind::mc_equiangular: r = mc_equiangular(sigma_t, t0, t1); break;
      case NumericalKind::mc_distance: r = mc_distance(sigma_t, t0, t1); break;
      case NumericalKind::mc_mis: r = mc_mis(sigma_t, t0, t1); break;
    }
    if (!std::isfinite(m_stderr)) m_stderr = 0;
    return std::isfinite(r) ? r : 0.0;
  }

 private:
  // Φ(-s)·D(d_el s + d_c c).
  double angular(double s, double c) const {
    return (*m_phase)(-s) * (*m_dist)(std::clamp(m_g.d_el * s + m_g.d_c * c, -1.0, 1.0));
  }

  // Optical path t + d at angle (s, c), c > 0.
  double path(double s, double c) const {
    const double k = s < 0 ? c / (1 - s) : (1 + s) / c;
    return (m_g.x_h + m_g.x_h_lo) + m_g.h * k;
  }

  // Integrand in θ: e^{-σt (t+d)}/h · Φ D.
  double f_theta(double sigma_t, SinCos a) const {
    if (!(a.c > 0)) return sigma_t > 0 ? 0.0 : angular(a.s, 0.0) / m_g.h;
    const double e = sigma_t > 0 ? std::exp(-sigma_t * path(a.s, a.c)) : 1.0;
    return e / m_g.h * angular(a.s, a.c);
  }

  // Geometry at ray parameter t: sin θ, cos θ and d.
  struct AtT {
    SinCos a;
    double d;
  };
  AtT at_t(double t) const {
    const double u = ray_light_u(m_g, t);
    const double r = std::hypot(1.0, u);
    return {{u / r, 1 / r}, m_g.h * r};
  }

  // Integrand in t: e^{-σt (t+d)} Φ D / d².
  double f_t(double sigma_t, double t) const {
    if (!std::isfinite(t)) return 0;
    const AtT p = at_t(t);
    const double e = sigma_t > 0 ? std::exp(-sigma_t * (t + p.d)) : 1.0;
    return e * angular(p.a.s, p.a.c) / (p.d * p.d);
  }

  double gauss(double sigma_t, double t0, double t1) const {
    const AngleInterval a = angle_interval(m_g, t0, t1);
    double sum = 0;
    for (int i = 0; i < m_n; ++i) {
      const double x = m_nodes[i];
      sum += m_weights[i] * f_theta(sigma_t, angle_at(a, 0.5 * (1 + x), 0.5 * (1 - x)));
    }
    return 0.5 * a.width * sum;
  }

  double raymarch(double sigma_t, double t0, double t1) const {
    double end = t1;
    if (std::isinf(t1)) {
      // e^{-σt (T - t0)} = 1e-17; without extinction there is no finite range: march in θ.
      end = sigma_t > 0 ? t0 + 17 * std::log(10.0) / sigma_t : inf;
      if (!std::isfinite(end)) return raymarch_angle(sigma_t, t0, t1);
    }
    const double dt = (end - t0) / m_n;
    double sum = 0;
    for (int i = 0; i < m_n; ++i) sum += f_t(sigma_t, t0 + (i + 0.5) * dt);
    return sum * dt;
  }

  double raymarch_angle(double sigma_t, double t0, double t1) const {
    const AngleInterval a = angle_interval(m_g, t0, t1);
    double sum = 0;
    for (int i = 0; i < m_n; ++i) {
      const double f = (i + 0.5) / m_n;
      sum += f_theta(sigma_t, angle_at(a, f, (m_n - i - 0.5) / m_n));
    }
    return sum * a.width / m_n;
  }

  SplitMix seeded(double sigma_t, double t0, double t1) const {
    SplitMix rng{0x5EED0000ull + static_cast<std::uint64_t>(m_kind) * 0x100000001ull +
                 static_cast<std::uint64_t>(m_n)};
    for (double v : {sigma_t, t0, t1, m_g.h, m_g.x_h, m_g.d_el, m_g.d_c}) rng.mix(v);
    return rng;
  }

  // Running mean and variance (Welford).
  struct Moments {
    double n = 0, mean = 0, m2 = 0;
    void add(double y) {
      n += 1;
      const double d = y - mean;
      mean += d / n;
      m2 += d * (y - mean);
    }
    double variance() const { return n > 1 ? m2 / (n - 1) : 0.0; }
  };

  double mc_equiangular(double sigma_t, double t0, double t1) {
    const AngleInterval a = angle_interval(m_g, t0, t1);
    SplitMix rng = seeded(sigma_t, t0, t1);
    Moments m;
    for (int i = 0; i < m_n; ++i) {
      const double xi = rng.uniform();
      m.add(a.width * f_theta(sigma_t, angle_at(a, xi, 1 - xi)));
    }
    m_stderr = std::sqrt(m.variance() / m.n);
    return m.mean;
  }

  // Distance sampling on [t0, t1]: pdf σt e^{-σt (t - t0)}/a, a = 1 - e^{-σt (t1 - t0)};
  // uniform in t when there is no extinction (or it underflows).
  struct DistanceSampler {
    bool exponential = false, possible = true;
    double sigma_t = 0, t0 = 0, len = 0, a = 0;
    DistanceSampler(double st, double t0_, double t1) : sigma_t(st), t0(t0_), len(t1 - t0_) {
      a = sigma_t > 0 ? (std::isinf(len) ? 1.0 : -std::expm1(-sigma_t * len)) : 0.0;
      exponential = a > 0;
      possible = exponential || std::isfinite(len);
    }
    double sample(double xi) const {
      return exponential ? t0 - std::log1p(-xi * a) / sigma_t : t0 + xi * len;
    }
    double pdf(double t) const {
      return exponential ? sigma_t * std::exp(-sigma_t * (t - t0)) / a : 1 / len;
    }
  };

  double mc_distance(double sigma_t, double t0, double t1) {
    const DistanceSampler ds(sigma_t, t0, t1);
    if (!ds.possible) return mc_equiangular(sigma_t, t0, t1);
    SplitMix rng = seeded(sigma_t, t0, t1);
    Moments m;
    for (int i = 0; i < m_n; ++i) {
      const double t = ds.sample(rng.uniform());
      double y = 0;
      if (std::isfinite(t)) {
        const AtT p = at_t(t);
        // f/pdf with the exponentials cancelled: a/σt · e^{-σt (t0 + d)} Φ D / d².
        y = ds.exponential
                ? ds.a / sigma_t * std::exp(-sigma_t * (t0 + p.d)) * angular(p.a.s, p.a.c) / (p.d * p.d)
                : ds.len * f_t(sigma_t, t);
      }
      m.add(y);
    }
    m_stderr = std::sqrt(m.variance() / m.n);
    return m.mean;
  }

  double mc_mis(double sigma_t, double t0, double t1) {
    const DistanceSampler ds(sigma_t, t0, t1);
    if (!ds.possible) return mc_equiangular(sigma_t, t0, t1);
    const AngleInterval a = angle_interval(m_g, t0, t1);
    const int n_e = (m_n + 1) / 2, n_d = m_n / 2;
    const double h = m_g.h;
    // Balance heuristic: Σ over all samples of f/(n_e p_e + n_d p_d), with d² multiplied
    // through: p_e d² = h/width, f d² = e^{-σt (t+d)} Φ D.
    auto contribution = [&](double t, SinCos sc, double d) {
      if (!std::isfinite(t) || !(d > 0)) return 0.0;
      const double e = sigma_t > 0 ? std::exp(-sigma_t * (t + d)) : 1.0;
      const double pe = a.width > 0 ? h / a.width : 0.0;
      const double den = n_e * pe + n_d * ds.pdf(t) * d * d;
      return den > 0 ? e * angular(sc.s, sc.c) / den : 0.0;
    };
    SplitMix rng = seeded(sigma_t, t0, t1);
    Moments me, md;
    for (int i = 0; i < n_e; ++i) {
      const double xi = rng.uniform();
      const SinCos sc = angle_at(a, xi, 1 - xi);
      if (!(sc.c > 0)) {
        me.add(0);
        continue;
      }
      const double t = m_g.x_h + m_g.x_h_lo + h * sc.s / sc.c;
      me.add(contribution(std::max(t, t0), sc, h / sc.c));
    }
    for (int i = 0; i < n_d; ++i) {
      const double t = ds.sample(rng.uniform());
      if (!std::isfinite(t)) {
        md.add(0);
        continue;
      }
      const AtT p = at_t(t);
      md.add(contribution(t, p.a, p.d));
    }
    m_stderr = std::sqrt(me.variance() * me.n + md.variance() * md.n);
    return me.mean * me.n + md.mean * md.n;
  }

  NumericalKind m_kind;
  int m_n;
  std::vector<double> m_nodes, m_weights;
  RayLightGeometry m_g;
  const CosinePolynomial* m_phase = nullptr;
  const CosinePolynomial* m_dist = nullptr;
  double m_stderr = 0;
};

}  // namespace

std::unique_ptr<SegmentMethod> make_numerical_method(NumericalKind kind, int n) {
  return std::make_unique<NumericalMethod>(kind, n);
}

}  // namespace haze::methods
