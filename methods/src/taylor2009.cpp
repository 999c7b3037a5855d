// Pegoraro et al. 2009's dual formulation: Φ·D as a truncated Taylor series in v (and 1/v)
// against the exact extinction integrals (derivation and the reading of the paper in
// taylor2009.hpp).
#include "haze/methods/taylor2009.hpp"

#include "haze/airlight/gauss_legendre.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
#include <string>
#include <vector>

#include "haze/airlight/expint.hpp"
#include "haze/airlight/moments.hpp"
#include "haze/methods/numerical.hpp"

namespace haze::methods {

using namespace haze::airlight;  // the integrand's types and special functions
namespace {

constexpr int kMaxTerms = 8;
using Series = std::array<double, kMaxTerms>;  // truncated power series, first K entries used

// c = a·b truncated to k terms.
Series mul(const Series& a, const Series& b, int k) {
  Series c{};
  for (int i = 0; i < k; ++i)
    for (int j = 0; i + j < k; ++j) c[i + j] += a[i] * b[j];
  return c;
}

// Σ c_n P_n(x(v)) as a truncated series, by the Legendre recurrence on series
// (P_{n+1} = ((2n+1) x P_n - n P_{n-1})/(n+1); stable for |x| ≤ 1, here x(0) = ±1 or ς(0)).
Series legendre_series(const CosinePolynomial& f, const Series& x, int k) {
  const auto& c = f.legendre();
  Series p0{}, p1 = x, sum{};
  p0[0] = 1;
  for (int i = 0; i < k; ++i) sum[i] = c[0] * p0[i];
  if (c.size() > 1)
    for (int i = 0; i < k; ++i) sum[i] += c[1] * p1[i];
  for (std::size_t n = 1; n + 1 < c.size(); ++n) {
    const Series xp = mul(x, p1, k);
    Series p2{};
    for (int i = 0; i < k; ++i) p2[i] = ((2.0 * n + 1) * xp[i] - n * p0[i]) / (n + 1.0);
    for (int i = 0; i < k; ++i) sum[i] += c[n + 1] * p2[i];
    p0 = p1;
    p1 = p2;
  }
  return sum;
}

const std::vector<double>& gl16(bool nodes) {
  const GaussLegendreRule& r = gauss_legendre(16);
  return nodes ? r.nodes : r.weights;
}

// out[j] = ∫_{va}^{va+dv} e^{-H(v - va)} v^{p(j)} dv by 16-point Gauss–Legendre,
// with p(j) = sign·j + offset.
void gauss_powers(double H, double va, double dv, int sign, int offset, std::span<double> out) {
  std::fill(out.begin(), out.end(), 0.0);
  const auto& x = gl16(true);
  const auto& w = gl16(false);
  for (int i = 0; i < 16; ++i) {
    const double s = 0.5 * dv * (1 + x[i]);
    const double v = va + s;
    const double step = sign > 0 ? v : 1 / v;
    double p = 0.5 * dv * w[i] * std::exp(-H * s) * (offset == 0 ? 1.0 : std::pow(v, offset));
    for (std::size_t j = 0; j < out.size(); ++j, p *= step) out[j] += p;
  }
}

// P_j = ∫_{va}^{vb} e^{-H(v - va)} v^j dv for j = 0..out.size()-1, [va, vb] ⊂ [0, 1].
void powers_low(double H, double va, double dv, std::span<double> out) {
  if (out.empty()) return;
  if (H * dv <= 8) return gauss_powers(H, va, dv, 1, 0, out);
  // H Δv > 8 with Δv ≤ 1: H > 8 > j, so the upward recurrence does not amplify errors.
  const double vb = va + dv, e = std::exp(-H * dv);
  out[0] = -std::expm1(-H * dv) / H;
  double pa = 1, pb = 1;  // va^j, vb^j
  for (std::size_t j = 1; j < out.size(); ++j) {
    pa *= va;
    pb *= vb;
    out[j] = (pa - pb * e) / H + static_cast<double>(j) / H * out[j - 1];
  }
}

// out[n-1] = G_{-n} = ∫_{va}^{vb} e^{-H(v - va)} v^{-n} dv for n = 1..out.size(), va > 0,
// vb ≤ ∞ (not n = 1 with H = 0 and vb = ∞, which diverges: callers handle it). Short intervals
// (finite, bandwidth H Δv ≤ 8, Δv ≤ va/2): 16-point Gauss–Legendre. Otherwise the closed form
// va^{1-n} e^{H va} E_n(H va) - e^{-HΔv} vb^{1-n} e^{H vb} E_n(H vb) (vb ≥ 1.5 va or H Δv > 8:
// the two terms do not cancel), or its H = 0 limit.
void neg_powers(double H, double va, double dv, std::span<double> out) {
  if (out.empty()) return;
  const double vb = va + dv;
  if (std::isfinite(dv) && H * dv <= 8 && dv <= 0.5 * va) return gauss_powers(H, va, dv, -1, -1, out);
  if (H == 0) {
    for (std::size_t j = 0; j < out.size(); ++j) {
      const double n = j + 1.0;
      if (j == 0) {
        out[j] = std::isinf(vb) ? INFINITY : std::log(vb / va);
        continue;
      }
      out[j] = (std::pow(va, 1 - n) - (std::isinf(vb) ? 0.0 : std::pow(vb, 1 - n))) / (n - 1);
    }
    return;
  }
  std::array<complex, kMaxTerms + 4> sa{}, sb{};
  const std::size_t nmax = out.size();
  expint_en_scaled(complex(H * va, 0), std::span(sa.data(), nmax));
  const double e = std::isfinite(vb) ? std::exp(-H * dv) : 0.0;
  if (e > 0) expint_en_scaled(complex(H * vb, 0), std::span(sb.data(), nmax));
  for (std::size_t j = 0; j < nmax; ++j) {
    const double n = j + 1.0;
    const double ta = std::pow(va, 1 - n) * sa[j].real();
    const double tb = e > 0 ? e * std::pow(vb, 1 - n) * sb[j].real() : 0.0;
    out[j] = ta - tb;
  }
}

// C = ∫_{va}^{vb} e^{-H(v - va)} dv/(v - i); 2 Re C = ∫ e^{-H(v - va)} 2v/(1 + v²) dv and
// 2 Im C = M_0. Closed form (s = v - i): S_1(H(va - i)) - e^{-HΔv} S_1(H(vb - i)) with
// S_1(z) = e^z E_1(z) (Re z ≥ 0); H = 0: log((vb - i)/(va - i)), or for vb = ∞ its imaginary
// part atan2(1, va) with an infinite real part. Short intervals
// (bandwidth ≤ 8, Δv ≤ |va - i|/2, where the difference would cancel): 16-point Gauss–Legendre.
std::complex<double> cauchy(double H, double va, double dv) {
  const std::complex<double> i(0, 1);
  const double vb = va + dv;
  if (std::isfinite(dv) && H * dv <= 8 && dv <= 0.5 * std::hypot(1.0, va)) {
    const auto& x = gl16(true);
    const auto& w = gl16(false);
    std::complex<double> sum = 0;
    for (int q = 0; q < 16; ++q) {
      const double sq = 0.5 * dv * (1 + x[q]);
      sum += 0.5 * dv * w[q] * std::exp(-H * sq) / (va + sq - i);
    }
    return sum;
  }
  if (H == 0) {
    // vb = ∞: Im C = ∫ dv/(1 + v²) = atan2(1, va); Re C diverges (callers that need it on an
    // infinite interval use their own limit).
    if (std::isinf(vb)) return {INFINITY, std::atan2(1.0, va)};
    return std::log((vb - i) / (va - i));
  }
  std::complex<double> c = expint_e1_scaled(H * (va - i));
  if (std::isfinite(vb)) {
    const double e = std::exp(-H * dv);
    if (e > 0) c -= e * expint_e1_scaled(H * (vb - i));
  }
  return c;
}

// G_m = ∫_{va}^{va+dv} e^{-H(v - va)} v^m dv for m = -n_neg..n_pos (out[m + n_neg]), on an
// interval inside v ∈ [√2 - 1, √2 + 1] (the middle region, finite). Short intervals (bandwidth
// H Δv ≤ 8 and Δv ≤ va/2): 16-point Gauss–Legendre. Otherwise m ≥ 0 by the upward recurrence
// (H Δv > 8 with Δv < 2.5 gives H > 3 ≥ m for the m ≤ 3 used, so it does not amplify errors,
// or Gauss–Legendre when H Δv ≤ 8) and m < 0 from e^{Hv} E_n(Hv), n = -m, at the two ends
// (vb ≥ 1.5 va there, so the two terms do not cancel).
void laurent_moments(double H, double va, double dv, int n_neg, int n_pos, std::span<double> out) {
  if (H * dv <= 8) {
    // Positive powers: Gauss–Legendre is exact to rounding for bandwidth ≤ 8 on Δv ≤ 2.5.
    gauss_powers(H, va, dv, 1, 0, out.subspan(n_neg, n_pos + 1));
  } else {
    powers_low(H, va, dv, out.subspan(n_neg, n_pos + 1));
  }
  if (n_neg == 0) return;
  std::array<double, kMaxTerms + 4> neg{};
  neg_powers(H, va, dv, std::span(neg.data(), n_neg));
  for (int i = 0; i < n_neg; ++i) out[i] = neg[n_neg - 1 - i];  // out[i] = G_{i - n_neg}
}

class Taylor2009Method final : public SegmentMethod {
 public:
  explicit Taylor2009Method(int terms) : m_k(std::clamp(terms, 1, kMaxTerms)) {}

  std::string name() const override { return "taylor:" + std::to_string(m_k); }

  void prepare(const RayLightGeometry& geometry, const CosinePolynomial& phase,
               const CosinePolynomial& distribution) override {
    m_g = geometry;
    taylor2009_coefficients(phase, distribution, geometry.d_el, geometry.d_c, Taylor2009Region::near_end,
                            std::span(m_low.data(), m_k));
    taylor2009_coefficients(phase, distribution, geometry.d_el, geometry.d_c, Taylor2009Region::middle,
                            std::span(m_mid.data(), m_k));
    taylor2009_coefficients(phase, distribution, geometry.d_el, geometry.d_c, Taylor2009Region::far_end,
                            std::span(m_high.data(), m_k));
  }

  double evaluate(double sigma_t, double t0, double t1) override {
    if (!(t1 > t0) || !(sigma_t >= 0)) return 0;
    // Regions u ≤ -1, |u| ≤ 1, u ≥ 1 (u = (t - x_h)/h).
    const double ta = m_g.x_h - m_g.h, tb = m_g.x_h + m_g.h;
    double sum = 0;
    if (t0 < ta) sum += outer(sigma_t, t0, std::min(t1, ta), false);
    if (t0 < tb && t1 > ta) sum += middle(sigma_t, std::max(t0, ta), std::min(t1, tb));
    if (t1 > tb) sum += outer(sigma_t, std::max(t0, tb), t1, true);
    return std::isfinite(sum) ? sum : 0.0;
  }

 private:
  // Outer regions: e^{-σt(t0+d0)}/h · Σ_k g_k ∫ e^{-H(v - v_a)} r^k dθ, r = v (near end, v ≤ √2-1)
  // or 1/v (far end, v ≥ √2+1).
  double outer(double sigma_t, double t0, double t1, bool high) {
    if (!(t1 > t0)) return 0;
    const SegmentEnds s = segment_ends(m_g, sigma_t, t0, t1);
    if (!(s.dv > 0)) return 0;
    // M_0 = 2 Im C (1/(v - i) = (v + i)/(v² + 1)), the same closed form as moments.cpp's.
    const std::complex<double> c = cauchy(s.H, s.v_a, s.dv);
    std::array<double, kMaxTerms> j{}, pq{};
    j[0] = 2 * c.imag();
    if (!high) {
      // J_1 = ∫ f v dθ = 2 Re C; J_k = 2 P_{k-2} - J_{k-2}.
      if (m_k > 1) j[1] = 2 * c.real();
      if (m_k > 2) powers_low(s.H, s.v_a, s.dv, std::span(pq.data(), m_k - 2));
      for (int k = 2; k < m_k; ++k) j[k] = 2 * pq[k - 2] - j[k - 2];
    } else {
      // K_1 = ∫ f dθ/v = 2 G_{-1} - 2 Re C (2/(v(1+v²)) = 2/v - 2v/(1+v²)); K_k = 2 G_{-k} - K_{k-2}.
      if (m_k > 1) neg_powers(s.H, s.v_a, s.dv, std::span(pq.data(), m_k));
      if (m_k > 1)
        j[1] = s.H == 0 && std::isinf(s.dv) ? std::log1p(1 / (s.v_a * s.v_a))  // ∫_{va}^∞ 2dv/(v(1+v²))
                                            : 2 * pq[0] - 2 * c.real();
      for (int k = 2; k < m_k; ++k) j[k] = 2 * pq[k - 1] - j[k - 2];
    }
    const auto& g = high ? m_high : m_low;
    double acc = 0;
    for (int k = 0; k < m_k; ++k) acc += g[k] * j[k];
    return std::exp(s.log_prefactor) * acc;
  }

  // Middle region |u| ≤ 1: Σ_k g_k T_k, T_k = ∫ e^{-H(v - v_a)} tan^k θ dθ, by
  //   T_0 = M_0,  T_1 = 2 Re C - G_{-1}   (tan θ dθ = (2v/(1+v²) - 1/v) dv, C as cauchy()),
  //   T_k = U_{k-2} - T_{k-2}             (tan^k = tan^{k-2} (sec² - 1), sec² θ dθ = du),
  //   U_j = ∫ e^{-H(v - v_a)} u^j du = 2^{-j-1} Σ_i a_i G_{2i-j-2},  (v²-1)^j (v²+1) = Σ_i a_i v^{2i}
  // (u = (v² - 1)/(2v), du = (v² + 1)/(2v²) dv).
  double middle(double sigma_t, double t0, double t1) {
    if (!(t1 > t0)) return 0;
    const SegmentEnds s = segment_ends(m_g, sigma_t, t0, t1);
    if (!(s.dv > 0)) return 0;
    const std::complex<double> c = cauchy(s.H, s.v_a, s.dv);
    const int jmax = std::max(m_k - 3, -1);  // highest U_j needed
    const int n_neg = std::max(jmax + 2, 1), n_pos = std::max(jmax, 0);
    std::array<double, 2 * kMaxTerms + 4> gbuf{};
    if (m_k > 1) laurent_moments(s.H, s.v_a, s.dv, n_neg, n_pos, std::span(gbuf.data(), n_neg + n_pos + 1));
    auto G = [&](int mm) { return gbuf[mm + n_neg]; };
    std::array<double, kMaxTerms> t{};
    t[0] = 2 * c.imag();
    if (m_k > 1) t[1] = 2 * c.real() - G(-1);
    for (int k = 2; k < m_k; ++k) {
      const int j = k - 2;
      // a_i: coefficients of (v² - 1)^j (v² + 1) in v², by binomials.
      std::array<double, kMaxTerms + 2> a{};
      for (int i = 0; i <= j; ++i) {
        double b = 1;
        for (int q = 0; q < i; ++q) b = b * (j - q) / (q + 1);
        const double c = ((j - i) % 2 == 0 ? 1.0 : -1.0) * b;  // coefficient of v^{2i} in (v²-1)^j
        a[i] += c;      // × 1
        a[i + 1] += c;  // × v²
      }
      double u = 0;
      for (int i = 0; i <= j + 1; ++i) u += a[i] * G(2 * i - j - 2);
      u = std::ldexp(u, -j - 1);
      t[k] = u - t[k - 2];
    }
    double acc = 0;
    for (int k = 0; k < m_k; ++k) acc += m_mid[k] * t[k];
    return std::exp(s.log_prefactor) * acc;
  }

  int m_k;
  RayLightGeometry m_g;
  std::array<double, kMaxTerms> m_low{}, m_mid{}, m_high{};
};

}  // namespace

void taylor2009_coefficients(const CosinePolynomial& phase, const CosinePolynomial& distribution,
                             double d_el, double d_c, Taylor2009Region region, std::span<double> out) {
  const int k = std::min<int>(static_cast<int>(out.size()), kMaxTerms);
  Series sn{}, cs{};
  if (region == Taylor2009Region::middle) {
    // sin θ = u (1 + u²)^{-1/2}, cos θ = (1 + u²)^{-1/2}; binomial series of (1 + u²)^{-1/2}.
    Series r{};
    double c = 1;
    for (int i = 0; i < k; i += 2) {
      r[i] = c;
      const double m = i / 2;
      c *= -(m + 0.5) / (m + 1);
    }
    for (int i = 0; i < k; ++i) {
      cs[i] = r[i];
      sn[i] = i >= 1 ? r[i - 1] : 0.0;
    }
  } else {
    // r = 1/(1 + v²); sin θ = ±(v² - 1) r (+ in v, - in w = 1/v); cos θ = 2v r.
    Series r{};
    for (int i = 0; i < k; i += 2) r[i] = (i / 2) % 2 == 0 ? 1.0 : -1.0;
    const double sgn = region == Taylor2009Region::far_end ? -1.0 : 1.0;
    for (int i = 0; i < k; ++i) {
      sn[i] = sgn * ((i >= 2 ? r[i - 2] : 0.0) - r[i]);
      cs[i] = i >= 1 ? 2 * r[i - 1] : 0.0;
    }
  }
  Series mu{}, vs{};
  for (int i = 0; i < k; ++i) {
    mu[i] = -sn[i];  // μ = -sin θ
    vs[i] = d_el * sn[i] + d_c * cs[i];
  }
  const Series g = mul(legendre_series(phase, mu, k), legendre_series(distribution, vs, k), k);
  for (int i = 0; i < k; ++i) out[i] = g[i];
  for (std::size_t i = k; i < out.size(); ++i) out[i] = 0;
}

std::unique_ptr<SegmentMethod> make_taylor2009_method(int terms) {
  return std::make_unique<Taylor2009Method>(terms);
}

}  // namespace haze::methods
