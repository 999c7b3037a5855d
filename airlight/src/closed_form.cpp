// The closed-form segment integral.
//
// Derivation (seed paper eq. 3-7, then a different basis than eq. 9-30):
//
// 1. Light angle. With h, x_h, d_el, d_c as in paper Table 1, u = (t - x_h)/h = tan θ gives
//    dt/d² = dθ/h and e^{-σt t} e^{-σt d} = e^{-σt x_h} e^{-H v(θ)}, v = tan θ + sec θ
//    (paper eq. 4, 6), H = σt h. The scattering point seen from the light lies in the
//    direction cos θ n + sin θ dir, so μ = -sin θ and ς = d_el sin θ + d_c cos θ:
//      A = e^{-σt x_h}/h ∫_{θa}^{θb} e^{-H v(θ)} Φ(-sin θ) D(d_el sin θ + d_c cos θ) dθ.
//    Factoring e^{-H v_a} out gives the prefactor e^{-σt (t0 + d0)}/h (optical path eye →
//    x(t0) → light), so thick media never underflow inside the sum.
// 2. Basis. Φ(-sin θ)·D(...) is a trigonometric polynomial of degree N = N_Φ + N_D:
//      Σ_{k=-N}^{N} γ_k e^{ikθ},
//    whose coefficients are bounded by max|Φ D| (unlike the monomial coefficients of eq. 20,
//    which grow like 2^N). They come from D's Legendre coefficients by Clenshaw's recurrence
//    run on cosine-series coefficients (trig_coefficients; no sampling, no transform) and a
//    cached set for Φ, once per (ray, light): they do not depend on σt, so every colour channel and every
//    lit interval of the ray shares them.
// 3. Moments. A = e^{-σt(t0+d0)}/h · [γ_0 M_0 + 2 Re Σ_{k≥1} γ_k M_k] with the trigonometric
//    moments M_k of e^{-H (v - v_a)}; moments.cpp computes them exactly from e^z E_1(z) at the
//    two ends (the partial fractions 1/(1+v²) = Im 1/(v - i) and its square, cf. paper eq.
//    23-28, which reduce every term to the known integrals quoted after eq. 28) and a
//    three-term recurrence run in its stable direction.
#include "haze/airlight/closed_form.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdio>
#include <utility>

#include "expint_detail.hpp"
#include "simd_detail.hpp"

namespace haze::airlight {

using cplx = std::complex<double>;

namespace {
// Orders below which trig_coefficients runs its recurrence in plain loops.
constexpr int kSmallOrder = 8;
}  // namespace

void trig_coefficients(const CosinePolynomial& f, double alpha, double beta, std::vector<cplx>& out,
                       std::vector<double>& scratch) {
  const int n = f.order();
  // With α sin θ + β cos θ = r cos(θ - θ0), r = |(α, β)|, e^{-iθ0} = (β - iα)/r:
  // F(θ) = G(θ - θ0), G(φ) = f(r cos φ) = Σ_j g_j e^{ijφ} with real g_j = g_{-j}
  // (legendre_fourier: Clenshaw's recurrence on the cosine series' coefficients, no sampling
  // and no transform), so c_k = e^{-ikθ0} g_k.
  const std::size_t slots = static_cast<std::size_t>(n) + 1;
  out.resize(slots);
  const double* c = f.legendre().data();
  if (n == 0) {  // a constant (isotropic lights, the isotropic phase)
    out[0] = c[0];
    return;
  }
  const double r = std::hypot(alpha, beta);
  if (scratch.size() < slots + legendre_fourier_scratch(n)) scratch.resize(slots + legendre_fourier_scratch(n));
  double* g = scratch.data();
  if (n < kSmallOrder) {
    // The same recurrence in plain loops (b_j at index j + 1, index 0 the mirror b_{-1} = b_1):
    // below a few SIMD vectors the dispatched kernel's set-up costs more than it saves.
    double buf[3][kSmallOrder + 3] = {};
    double *b0 = buf[0], *b1 = buf[1], *b2 = buf[2];
    for (int k = n; k >= 0; --k) {
      const double ak = 0.5 * r * (2.0 * k + 1.0) / (k + 1.0), bk = -(k + 1.0) / (k + 2.0);
      b1[0] = b1[2];
      for (int j = 0; j <= n - k; ++j) b0[j + 1] = ak * (b1[j] + b1[j + 2]) + bk * b2[j + 1];
      b0[1] += c[k];
      double* t = b2;
      b2 = b1;
      b1 = b0;
      b0 = t;
    }
    for (int j = 0; j <= n; ++j) g[j] = b1[j + 1];
  } else {
    legendre_fourier(c, n, r, g, g + slots);
  }
  out[0] = g[0];
  // e^{-ikθ0} = w^{16q} w^s (k = 16q + s): both factors from long double chains (one rounding
  // each, no drift over k; 16 + n/16 long double steps instead of n), their product in double
  // (a few ulps in all).
  constexpr int S = 16;
  const long double wr = r > 0 ? beta / static_cast<long double>(r) : 1.0L;
  const long double wi = r > 0 ? -alpha / static_cast<long double>(r) : 0.0L;
  double lo_r[S], lo_i[S];
  long double pr = 1, pi = 0;
  for (int s = 0; s < S; ++s) {
    lo_r[s] = static_cast<double>(pr);
    lo_i[s] = static_cast<double>(pi);
    const long double tr = pr * wr - pi * wi;
    pi = pr * wi + pi * wr;
    pr = tr;
  }
  const long double hr = pr, hi = pi;  // w^S
  long double ar = 1, ai = 0;           // w^{Sq}
  for (int k0 = 0; k0 <= n; k0 += S) {
    const double br = static_cast<double>(ar), bi = static_cast<double>(ai);
    for (int s = k0 == 0 ? 1 : 0; s < S && k0 + s <= n; ++s) {
      const int k = k0 + s;
      out[k] = cplx((br * lo_r[s] - bi * lo_i[s]) * g[k], (br * lo_i[s] + bi * lo_r[s]) * g[k]);
    }
    const long double tr = ar * hr - ai * hi;
    ai = ar * hi + ai * hr;
    ar = tr;
  }
}

ClosedFormMethod::ClosedFormMethod(double tol) : m_tol(tol > 0 ? std::clamp(tol, 1e-14, 0.1) : 0.0) {}

std::string ClosedFormMethod::name() const {
  if (m_tol == 0) return "closed-form";
  char buf[48];
  std::snprintf(buf, sizeof buf, "closed-form:%.3g", m_tol);
  return buf;
}

// The shortcuts of a requested mixed error TOL (closed_form.hpp), the first two each within
// TOL/2 (they act on different routes, the third with the second's far tail: its pieces' sum
// is bounded by the same TOL/2 as each short interval, the pieces' weights summing to < 1.2). With X = max_k |γ_k|:
// |γ_k| = |(1/2π) ∫ Φ D e^{-ikθ} dθ| ≤ max|Φ D| on the circle ≤ max|Φ|·max|D|, so
// X·M_0·e^{-σt(t0+d0)}/h ≤ B of conventions §3 (B's integral over the segment is the
// prefactor times M_0 = ∫ e^{-H(v - v_a)} dθ), and |M_k| ≤ M_0 for every k.
//  1. Dropping γ_k for k > K changes A by at most 2 Σ_{k>K} |γ_k| M_0 times the prefactor;
//     with that sum ≤ TOL·1e-3·X/4 the mixed error it adds is ≤ TOL/2.
//  2. The far-tail route (moments.cpp: H < 1, H v_a > 100, pieces of H Δv = 2 from v_a)
//     stopped at c optical depths leaves out, of each M_k (k ≥ 1), at most
//     ∫_{c/H}^∞ e^{-Hx} 2dx/(1 + v_a²) = 2e^{-c}/(H(1 + v_a²)), while M_0 ≥ the first
//     piece's (1 - e^{-2})/H · 2/(1 + (v_a + 2/H)²) ≥ 2/(1.2 H (1 + v_a²)) (there 2/H ≤
//     v_a/50); so the sum changes by at most 2 Σ_{k≥1}|γ_k| · 1.2 e^{-c} M_0, a mixed error
//     ≤ 2.4e3 e^{-c} S with S = Σ_{k≥1}|γ_k|/X, and c = ln(4.8e3 S/TOL) keeps it ≤ TOL/2.
//  3. The short-interval rule (moments.cpp; bandwidth β = (NΔθ + HΔv)/2 ≤ 2, the singularity
//     at θ = π/2 at least 10 interval lengths away) with n Gauss–Legendre nodes: on the
//     Bernstein ellipse E_ρ of the interval (ρ ≤ 20) the integrand is at most e^{βb} times its
//     size on the interval, b = (ρ - 1/ρ)/2, so each node rule's error is at most
//     E_n = min_ρ (64/15) e^{2b} ρ^{-2n}/(ρ² - 1) (Trefethen 2008, Thm 4.5) of
//     Σ|γ_k| ≤ (2N + 1) X times the interval; M_0 ≥ Δθ e^{-HΔv} ≥ Δθ e^{-4}, so the mixed
//     error is ≤ (2N + 1) e^4 1e3 E_n, and n is the fewest nodes with that ≤ TOL/2 (the far
//     tail's pieces are shorter still). The E_n below are that minimum over ρ, computed once.
int short_rule_nodes(double tol, std::size_t n) {
  static constexpr double kE[13] = {0,       0,       0,        6.79e-4,  8.59e-6,  7.21e-8, 4.32e-10,
                                    1.94e-12, 6.76e-15, 1.88e-17, 4.71e-20, 1.18e-22, 2.94e-25};
  const double limit = 0.5 * tol / ((2.0 * static_cast<double>(n) + 1) * std::exp(4.0) * 1e3);
  for (int nodes = 4; nodes < 12; ++nodes)
    if (kE[nodes] <= limit) return nodes;
  return 12;
}

void ClosedFormMethod::apply_tolerance() {
  m_workspace.far_tail_depth = 46;
  m_workspace.short_nodes = 12;
  if (m_tol == 0 || m_gamma.size() <= 1) return;
  // |Re γ| + |Im γ| ≥ |γ| stands for |γ| in the sums (no square root per term: it only
  // makes the tail and S larger, the bounds safer).
  auto mag = [](const cplx& g) { return std::abs(g.real()) + std::abs(g.imag()); };
  double x2 = 0;
  for (const cplx& g : m_gamma) x2 = std::max(x2, std::norm(g));
  if (!(x2 > 0)) return;
  const double x = std::sqrt(x2);
  const double budget = 0.25 * m_tol * 1e-3 * x;
  std::size_t keep = m_gamma.size();
  double tail = 0;
  while (keep > 1 && tail + mag(m_gamma[keep - 1]) <= budget) tail += mag(m_gamma[--keep]);
  m_gamma.resize(keep);
  double s = 0;
  for (std::size_t k = 1; k < keep; ++k) s += mag(m_gamma[k]);
  s /= x;
  m_workspace.far_tail_depth = std::min(46.0, std::log(4.8e3 * std::max(s, 1.0) / m_tol));
  m_workspace.short_nodes = short_rule_nodes(m_tol, keep - 1);
}

void ClosedFormMethod::prepare(const RayLightGeometry& geometry, const CosinePolynomial& phase,
                               const CosinePolynomial& distribution) {
  m_geometry = geometry;
  // Φ(-sin θ) depends on the medium only: transform once and cache by content.
  if (m_phase_key != phase.legendre()) {
    m_phase_key = phase.legendre();
    trig_coefficients(phase, -1.0, 0.0, m_phase_trig, m_samples);
  }
  trig_coefficients(distribution, geometry.d_el, geometry.d_c, m_light_trig, m_samples);
  // γ = φ * δ over k = -N..N; only k ≥ 0 is stored (γ_{-k} = conj γ_k).
  const int np = static_cast<int>(m_phase_trig.size()) - 1;
  const int nd = static_cast<int>(m_light_trig.size()) - 1;
  const int n = np + nd;
  m_gamma_re.assign(n + 1, 0.0);
  m_gamma_im.assign(n + 1, 0.0);
  if (n <= 8) {
    // Low order: a direct double loop (the split form below costs more than it saves here).
    m_gamma.assign(n + 1, cplx(0, 0));
    auto phi = [&](int k) { return k >= 0 ? m_phase_trig[k] : std::conj(m_phase_trig[-k]); };
    auto del = [&](int k) { return k >= 0 ? m_light_trig[k] : std::conj(m_light_trig[-k]); };
    for (int i = -np; i <= np; ++i)
      for (int j = -nd; j <= nd; ++j)
        if (i + j >= 0) m_gamma[i + j] += phi(i) * del(j);
    for (int k = 0; k <= n; ++k) {
      m_gamma_re[k] = m_gamma[k].real();
      m_gamma_im[k] = m_gamma[k].imag();
    }
  } else {
    // The longer factor (usually the light's) two-sided and zero-padded, the shorter one
    // two-sided, both split into real and imaginary parts; convolve_trig runs the outputs k
    // across SIMD lanes and the sum over the shorter factor in registers.
    // Cost per output vector: the shorter of the two index ranges times 4 products, 2 for the
    // phase as the outer factor (its coefficients are alternately real and imaginary).
    const double lanes = static_cast<double>(batch_lanes());
    const double phase_outer = 2.0 * std::min(2.0 * np + 1, 2.0 * nd + lanes);
    const double light_outer = 4.0 * std::min(2.0 * nd + 1, 2.0 * np + lanes);
    const bool light_inner = phase_outer <= light_outer;
    const auto& inner = light_inner ? m_light_trig : m_phase_trig;
    const auto& outer = light_inner ? m_phase_trig : m_light_trig;
    const int ni = light_inner ? nd : np, no = light_inner ? np : nd;
    const std::size_t width = 2 * static_cast<std::size_t>(ni) + 1 + 2 * kConvolvePad;
    m_delta_re.assign(width, 0.0);
    m_delta_im.assign(width, 0.0);
    for (int j = 0; j <= ni; ++j) {
      m_delta_re[kConvolvePad + ni + j] = m_delta_re[kConvolvePad + ni - j] = inner[j].real();
      m_delta_im[kConvolvePad + ni + j] = inner[j].imag();
      m_delta_im[kConvolvePad + ni - j] = -inner[j].imag();
    }
    m_outer_re.resize(2 * static_cast<std::size_t>(no) + 1);
    m_outer_im.resize(2 * static_cast<std::size_t>(no) + 1);
    for (int i = 0; i <= no; ++i) {
      m_outer_re[no + i] = m_outer_re[no - i] = outer[i].real();
      m_outer_im[no + i] = outer[i].imag();
      m_outer_im[no - i] = -outer[i].imag();
    }
    m_gamma_re.resize(n + 1 + kConvolvePad);
    m_gamma_im.resize(n + 1 + kConvolvePad);
    convolve_trig(m_outer_re.data(), m_outer_im.data(), no, light_inner, m_delta_re.data(), m_delta_im.data(), ni, n,
                  m_gamma_re.data(), m_gamma_im.data());
    m_gamma.resize(n + 1);
    for (int k = 0; k <= n; ++k) m_gamma[k] = cplx(m_gamma_re[k], m_gamma_im[k]);
  }
  apply_tolerance();
  m_workspace.forget_gamma();  // the per-H adjoint solutions belong to the old γ
  m_moments.resize(m_gamma.size());
  m_batch_ray = {geometry.h, geometry.x_h, geometry.x_h_lo, std::log(geometry.h), total_order(),
                 m_gamma_re.data(), m_gamma_im.data()};
}

double ClosedFormMethod::evaluate(double sigma_t, double t0, double t1) {
  if (!(t1 > t0)) return 0;
  return evaluate_ends(segment_ends(m_geometry, sigma_t, t0, t1));
}

double ClosedFormMethod::evaluate_ends(const SegmentEnds& ends) {
  const double sum = trig_moment_sum(ends, m_gamma, m_moments, m_workspace, m_last_route);
  if (sum == 0 || !std::isfinite(sum)) return 0;
  // e^{log prefactor} · sum, combined in the exponent so that neither factor over- or
  // underflows on its own (with the batched kernels' exp and log, which leave exponents
  // beyond 700 to this path).
  const double expo = ends.log_prefactor + detail::lane_log(std::abs(sum));
  return std::copysign(expo > 700 ? std::exp(expo) : detail::lane_exp(expo), sum);
}

}  // namespace haze::airlight

namespace haze::airlight {

void ClosedFormMethod::evaluate_batch(std::span<const double> sigma_t, std::span<const double> t0,
                                      std::span<const double> t1, std::span<double> out) {
  const std::size_t n = out.size();
  assert(sigma_t.size() == n && t0.size() == n && t1.size() == n &&
         "evaluate_batch: spans of unequal length");
  if (m_tol > 0) {
    // The kernels run the full-precision rules; the shortcuts of a tolerance are scalar.
    for (std::size_t i = 0; i < n; ++i) out[i] = evaluate(sigma_t[i], t0[i], t1[i]);
    return;
  }
  if (m_lane_scalar.size() < n) m_lane_scalar.resize(n);
  closed_form_batch(m_batch_ray, sigma_t.data(), t0.data(), t1.data(), n, out.data(),
                    m_lane_scalar.data(), m_batch_scratch);
  // Lanes on the routes the kernels leave out (σt = 0, short intervals, very long Olver solves).
  for (std::size_t i = 0; i < n; ++i)
    if (m_lane_scalar[i]) out[i] = evaluate(sigma_t[i], t0[i], t1[i]);
}

void ClosedFormMethod::evaluate_batch(double sigma_t, std::span<const double> t0,
                                      std::span<const double> t1, std::span<double> out) {
  m_lane_sigma.assign(out.size(), sigma_t);
  evaluate_batch(std::span<const double>(m_lane_sigma), t0, t1, out);
}

}  // namespace haze::airlight

namespace haze::airlight {

void ClosedFormRayBatch::clear() {
  m_rays.clear();
  m_ray_log_h.clear();
  m_ray_gamma.clear();
  m_ray_of.clear();
  m_sigma.clear();
  m_t0.clear();
  m_t1.clear();
  m_prepared = -1;
}

int ClosedFormRayBatch::add_ray(const RayLightGeometry& geometry, const CosinePolynomial& phase,
                                const CosinePolynomial& distribution) {
  m_phase = &phase;
  m_distribution = &distribution;
  m_method.prepare(geometry, phase, distribution);
  m_prepared = static_cast<int>(m_rays.size());
  m_rays.push_back(geometry);
  const BatchRay& b = m_method.batch_ray();
  m_order = b.order;
  m_ray_log_h.push_back(b.log_h);
  m_ray_gamma.insert(m_ray_gamma.end(), b.gamma_re, b.gamma_re + b.order + 1);
  m_ray_gamma.insert(m_ray_gamma.end(), b.gamma_im, b.gamma_im + b.order + 1);
  return m_prepared;
}

void ClosedFormRayBatch::add_lane(int ray, double sigma_t, double t0, double t1) {
  m_ray_of.push_back(ray);
  m_sigma.push_back(sigma_t);
  m_t0.push_back(t0);
  m_t1.push_back(t1);
}

std::span<const double> ClosedFormRayBatch::evaluate() {
  const std::size_t count = m_ray_of.size();
  const std::size_t terms = static_cast<std::size_t>(m_order) + 1;
  m_h.resize(count);
  m_x_h.resize(count);
  m_x_h_lo.resize(count);
  m_log_h.resize(count);
  m_gamma_re.resize(terms * count);
  m_gamma_im.resize(terms * count);
  m_out.resize(count);
  m_scalar.resize(count);
  for (std::size_t i = 0; i < count; ++i) {
    const RayLightGeometry& g = m_rays[m_ray_of[i]];
    m_h[i] = g.h;
    m_x_h[i] = g.x_h;
    m_x_h_lo[i] = g.x_h_lo;
    m_log_h[i] = m_ray_log_h[m_ray_of[i]];
    const double* gamma = &m_ray_gamma[2 * terms * m_ray_of[i]];
    for (std::size_t k = 0; k < terms; ++k) {
      m_gamma_re[k * count + i] = gamma[k];
      m_gamma_im[k * count + i] = gamma[terms + k];
    }
  }
  BatchRay ray;
  ray.order = m_order;
  ray.lane_h = m_h.data();
  ray.lane_x_h = m_x_h.data();
  ray.lane_x_h_lo = m_x_h_lo.data();
  ray.lane_log_h = m_log_h.data();
  ray.lane_gamma_re = m_gamma_re.data();
  ray.lane_gamma_im = m_gamma_im.data();
  if (count > 0)
    closed_form_batch(ray, m_sigma.data(), m_t0.data(), m_t1.data(), count, m_out.data(),
                      m_scalar.data(), m_scratch);
  // Lanes on the routes the kernels leave out, by the scalar path of their own ray.
  for (std::size_t i = 0; i < count; ++i) {
    if (!m_scalar[i]) continue;
    if (m_prepared != m_ray_of[i]) {
      m_method.prepare(m_rays[m_ray_of[i]], *m_phase, *m_distribution);
      m_prepared = m_ray_of[i];
    }
    m_out[i] = m_method.evaluate(m_sigma[i], m_t0[i], m_t1[i]);
  }
  return {m_out.data(), count};
}

}  // namespace haze::airlight
