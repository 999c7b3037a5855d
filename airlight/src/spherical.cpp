// Real spherical harmonics in the light frame, and D restricted to a view ray's great circle.
//
// Derivation of circle_coefficients (the closed form's per-(ray, light) coefficients).
//
// 1. Why D is a trigonometric polynomial along the ray. Seen from the light, the scattering point
//    at light angle θ lies in the direction ω(θ) = cos θ · e_c + sin θ · v (closed_form.cpp,
//    step 1): one great circle, spanned by the unit vector to the closest point and the ray's
//    direction. r^l Y_l^m is a homogeneous polynomial of degree l in the Cartesian components
//    (x, y, z) (S_l^m(z)/(1 − z²)^{m/2} is a polynomial of degree l − m in z with the parity of
//    l − m, and (1 − z²)^{m/2} cos mC, (1 − z²)^{m/2} sin mC are Re and Im (x + iy)^m; the
//    missing powers of r are filled in by r² = 1 on the sphere). On the circle each component
//    is a·cos θ + b·sin θ, a trigonometric polynomial of degree 1, so a product of l of them has
//    degree l. Hence F(θ) = D(ω(θ)) = Σ_{k=−N}^{N} c_k e^{ikθ} for an expansion of degree N,
//    with c_{−k} = conj c_k (F is real): the Σ γ_k M_k machinery of the closed form applies
//    with these c_k in place of the zonal ones.
// 2. Exact coefficients from samples. At M equispaced angles θ_j = 2πj/M,
//      (1/M) Σ_j F(θ_j) e^{−ikθ_j} = Σ_{k'} c_{k'} (1/M) Σ_j e^{i(k'−k)θ_j} = Σ_{k' ≡ k mod M} c_{k'},
//    and for |k| ≤ N, M > 2N the only k' in [−N, N] with k' ≡ k (mod M) is k itself: the
//    discrete Fourier transform returns c_0..c_N exactly (up to rounding). We take M = 2N + 2.
// 3. Half the samples by parity. M is even, so θ_j + π is a sample too, and ω(θ + π) = −ω(θ).
//    Y_l^m(−ω) = (−1)^l Y_l^m(ω): with E and O the sums over even and odd l, F(θ_j) = E_j + O_j
//    and F(θ_j + π) = E_j − O_j. Summing the two halves,
//      c_k = (2/M) Σ_{j<M/2} P_j e^{−ikθ_j},   P = E for even k, O for odd k,
//    so N + 1 evaluations (each O(N²): the reduced Legendre recurrence per m, accumulated as it
//    runs) and a transform of (N + 1)² complex terms. Rounding: each c_k is a mean of N + 1
//    terms bounded by max|E|, max|O| ≤ Σ_l ‖D_l‖ (a few times max|D| for smooth profiles).
// 4. The zonal case. When a_{l,m} = b_l δ_{m0}, D(ω) = Σ b_l P_l(axis·ω) and
//    axis·ω(θ) = d_c cos θ + d_el sin θ (d_c = axis·e_c, d_el = axis·v): exactly the F that
//    trig_coefficients(f, d_el, d_c) expands, there by Clenshaw's recurrence on cosine-series
//    coefficients in O(N²/2) without sampling. The general case costs O(N³) (N + 1 evaluations
//    of O(N²)); a rotation of the expansion to the circle's frame (Wigner D-matrices, then the
//    equator values S_l^m(0)) costs O(N³) too, with more delicate recurrences, so we sample.
//
// Evaluation. For each m the reduced functions q_l^m = S_l^m/sin^m γ are run upward in l
// (schmidt_legendre_reduced's recurrence, factors tabulated once per distribution) and
// accumulated against a_{l,m} and a_{l,−m} in two parity classes; the factor sin^m γ (cos mC,
// sin mC) is Re, Im of (x + iy)^m, formed by complex multiplication (error ~m ulps, no atan2,
// no division by sin γ at the poles).
#include "haze/airlight/spherical.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <utility>

namespace haze::airlight {

using cplx = std::complex<double>;

Vec3 LightFrame::local(Vec3 w) const {
  const Vec3 z = axis;
  Vec3 x = c0 - dot(c0, z) * z;
  if (!(length(x) > 1e-9 * length(c0))) {
    // c0 (nearly) along the axis: the world axis least aligned with it.
    const double ax = std::abs(z.x), ay = std::abs(z.y), az = std::abs(z.z);
    const Vec3 e = ax <= ay && ax <= az ? Vec3{1, 0, 0} : (ay <= az ? Vec3{0, 1, 0} : Vec3{0, 0, 1});
    x = e - dot(e, z) * z;
  }
  x = normalized(x);
  const Vec3 y = cross(x, z);
  return {dot(w, x), dot(w, y), dot(w, z)};
}

void schmidt_legendre_reduced(int n, double x, std::span<double> out) {
  if (n < 0) return;
  double diag = 1;
  for (int m = 0; m <= n; ++m) {
    if (m == 1) diag = 1;
    else if (m >= 2) diag *= std::sqrt((2.0 * m - 1) / (2.0 * m));
    double q2 = 0, q1 = diag;
    out[static_cast<std::size_t>(m) * (m + 1) / 2 + m] = diag;
    for (int l = m + 1; l <= n; ++l) {
      const double q = ((2.0 * l - 1) * x * q1 - std::sqrt((l - 1.0) * (l - 1.0) - 1.0 * m * m) * q2) /
                       std::sqrt(1.0 * l * l - 1.0 * m * m);
      out[static_cast<std::size_t>(l) * (l + 1) / 2 + m] = q;
      q2 = q1;
      q1 = q;
    }
  }
}

SphericalHarmonics::SphericalHarmonics() { build_tables(); }

SphericalHarmonics SphericalHarmonics::from_coefficients(std::span<const double> a) {
  SphericalHarmonics r;
  int n = 0;  // the largest N with (N + 1)² ≤ a.size()
  while (static_cast<std::size_t>(n + 2) * static_cast<std::size_t>(n + 2) <= a.size()) ++n;
  if (a.empty()) {
    r.m_degree = 0;
    r.m_a = {0.0};
  } else {
    r.m_degree = n;
    r.m_a.assign(a.begin(), a.begin() + static_cast<std::ptrdiff_t>((n + 1) * (n + 1)));
  }
  r.build_tables();
  return r;
}

SphericalHarmonics SphericalHarmonics::zonal(std::span<const double> b) {
  const int n = b.empty() ? 0 : static_cast<int>(b.size()) - 1;
  std::vector<double> a(static_cast<std::size_t>(n + 1) * (n + 1), 0.0);
  for (int l = 0; l < static_cast<int>(b.size()); ++l) a[index(l, 0)] = b[l];
  return from_coefficients(a);
}

bool SphericalHarmonics::is_zonal() const {
  for (int l = 1; l <= m_degree; ++l)
    for (int m = -l; m <= l; ++m)
      if (m != 0 && m_a[index(l, m)] != 0) return false;
  return true;
}

std::vector<double> SphericalHarmonics::zonal_part() const {
  std::vector<double> b(m_degree + 1);
  for (int l = 0; l <= m_degree; ++l) b[l] = m_a[index(l, 0)];
  return b;
}

void SphericalHarmonics::build_tables() {
  const int n = m_degree;
  const std::size_t total = static_cast<std::size_t>(n + 1) * (n + 2) / 2;
  m_cos_by_m.assign(total, 0.0);
  m_sin_by_m.assign(total, 0.0);
  m_alpha.assign(total, 0.0);
  m_beta.assign(total, 0.0);
  m_diag.assign(n + 1, 1.0);
  m_start.assign(n + 1, 0);
  std::size_t s = 0;
  double diag = 1;
  for (int m = 0; m <= n; ++m) {
    if (m >= 2) diag *= std::sqrt((2.0 * m - 1) / (2.0 * m));
    m_diag[m] = m == 0 ? 1.0 : diag;
    m_start[m] = s;
    for (int l = m; l <= n; ++l, ++s) {
      m_cos_by_m[s] = m_a[index(l, m)];
      m_sin_by_m[s] = m == 0 ? 0.0 : m_a[index(l, -m)];
      if (l > m) {
        const double den = std::sqrt(1.0 * l * l - 1.0 * m * m);
        m_alpha[s] = (2.0 * l - 1) / den;
        m_beta[s] = std::sqrt((l - 1.0) * (l - 1.0) - 1.0 * m * m) / den;
      }
    }
  }
}

void SphericalHarmonics::even_odd(Vec3 w, double& even, double& odd) const {
  const double r = length(w);
  if (!(r > 0)) w = {0, 0, 1};
  else w = (1.0 / r) * w;
  const double z = std::clamp(w.z, -1.0, 1.0);
  const int n = m_degree;
  double sum[2] = {0, 0};
  double pr = 1, pi = 0;  // (x + iy)^m
  for (int m = 0; m <= n; ++m) {
    const std::size_t s = m_start[m];
    const double* ac = m_cos_by_m.data() + s;
    const double* as = m_sin_by_m.data() + s;
    const double* al = m_alpha.data() + s;
    const double* be = m_beta.data() + s;
    double c[2] = {0, 0}, d[2] = {0, 0};  // by parity of l
    double q2 = 0, q1 = m_diag[m];
    c[m & 1] += ac[0] * q1;
    d[m & 1] += as[0] * q1;
    const int len = n - m;
    for (int i = 1; i <= len; ++i) {
      const double q = al[i] * z * q1 - be[i] * q2;
      c[(m + i) & 1] += ac[i] * q;
      d[(m + i) & 1] += as[i] * q;
      q2 = q1;
      q1 = q;
    }
    sum[0] += pr * c[0] + pi * d[0];
    sum[1] += pr * c[1] + pi * d[1];
    const double tr = pr * w.x - pi * w.y;
    pi = pr * w.y + pi * w.x;
    pr = tr;
  }
  even = sum[0];
  odd = sum[1];
}

void SphericalHarmonics::even_odd_many(const double* x, const double* y, const double* z, int count,
                                       double* even, double* odd, std::vector<double>& scratch) const {
  const std::size_t c = static_cast<std::size_t>(std::max(count, 0));
  scratch.resize(8 * c);
  double* __restrict qa = scratch.data();  // q_{l-1}
  double* __restrict qb = qa + c;          // q_{l-2}, overwritten by q_l
  double* __restrict acc[2][2] = {{qb + c, qb + 2 * c}, {qb + 3 * c, qb + 4 * c}};  // [cos|sin][parity]
  double* __restrict wr = qb + 5 * c;
  double* __restrict wi = qb + 6 * c;
  for (std::size_t j = 0; j < c; ++j) {
    wr[j] = 1;
    wi[j] = 0;
    even[j] = odd[j] = 0;
  }
  const int n = m_degree;
  for (int m = 0; m <= n; ++m) {
    const std::size_t s = m_start[m];
    const double* ac = m_cos_by_m.data() + s;
    const double* as = m_sin_by_m.data() + s;
    const double* al = m_alpha.data() + s;
    const double* be = m_beta.data() + s;
    const double diag = m_diag[m];
    const int p0 = m & 1;
    for (std::size_t j = 0; j < c; ++j) {
      qa[j] = diag;
      qb[j] = 0;
      acc[0][p0][j] = ac[0] * diag;
      acc[1][p0][j] = as[0] * diag;
      acc[0][1 - p0][j] = 0;
      acc[1][1 - p0][j] = 0;
    }
    double* __restrict q1 = qa;
    double* __restrict q2 = qb;
    const int len = n - m;
    for (int i = 1; i <= len; ++i) {
      const double a = al[i], b = be[i], kc = ac[i], ks = as[i];
      double* __restrict tc = acc[0][(m + i) & 1];
      double* __restrict ts = acc[1][(m + i) & 1];
      for (std::size_t j = 0; j < c; ++j) {
        const double q = a * z[j] * q1[j] - b * q2[j];
        q2[j] = q;
        tc[j] += kc * q;
        ts[j] += ks * q;
      }
      std::swap(q1, q2);
    }
    for (std::size_t j = 0; j < c; ++j) {
      even[j] += wr[j] * acc[0][0][j] + wi[j] * acc[1][0][j];
      odd[j] += wr[j] * acc[0][1][j] + wi[j] * acc[1][1][j];
      const double tr = wr[j] * x[j] - wi[j] * y[j];
      wi[j] = wr[j] * y[j] + wi[j] * x[j];
      wr[j] = tr;
    }
  }
}

double SphericalHarmonics::operator()(Vec3 local) const {
  double e = 0, o = 0;
  even_odd(local, e, o);
  return e + o;
}

double SphericalHarmonics::at_angles(double gamma, double c) const {
  const double s = std::sin(gamma);
  return (*this)(Vec3{s * std::cos(c), s * std::sin(c), std::cos(gamma)});
}

double SphericalHarmonics::sphere_integral() const { return 4 * std::numbers::pi * m_a[0]; }

SphericalHarmonics SphericalHarmonics::operator*(double s) const {
  std::vector<double> a = m_a;
  for (double& v : a) v *= s;
  return from_coefficients(a);
}

void circle_coefficients(const SphericalHarmonics& d, Vec3 a, Vec3 b, std::vector<cplx>& out,
                         CircleWorkspace& ws) {
  const int n = d.degree();
  const int half = n + 1, samples = 2 * half;  // M = 2N + 2 (step 2)
  if (ws.samples != samples) {
    ws.samples = samples;
    ws.cos_table.resize(samples);
    ws.sin_table.resize(samples);
    // cos, sin of 2πq/M from the first octant's angles by symmetry would save a few ulps; the
    // library's sin and cos are already correctly rounded to within an ulp here.
    for (int q = 0; q < samples; ++q) {
      const double t = 2 * std::numbers::pi * q / samples;
      ws.cos_table[q] = std::cos(t);
      ws.sin_table[q] = std::sin(t);
    }
  }
  ws.values.resize(2 * static_cast<std::size_t>(half));
  ws.x.resize(half);
  ws.y.resize(half);
  ws.z.resize(half);
  double* even = ws.values.data();
  double* odd = even + half;
  for (int j = 0; j < half; ++j) {
    const double cj = ws.cos_table[j], sj = ws.sin_table[j];
    ws.x[j] = cj * a.x + sj * b.x;
    ws.y[j] = cj * a.y + sj * b.y;
    ws.z[j] = std::clamp(cj * a.z + sj * b.z, -1.0, 1.0);
  }
  d.even_odd_many(ws.x.data(), ws.y.data(), ws.z.data(), half, even, odd, ws.scratch);
  out.resize(static_cast<std::size_t>(n) + 1);
  const double scale = 1.0 / half;  // 2/M
  for (int k = 0; k <= n; ++k) {
    const double* p = (k & 1) ? odd : even;
    double re = 0, im = 0;
    int q = 0;  // j·k mod M
    for (int j = 0; j < half; ++j) {
      re += p[j] * ws.cos_table[q];
      im -= p[j] * ws.sin_table[q];
      q += k;
      if (q >= samples) q -= samples;
    }
    out[k] = cplx(re * scale, k == 0 ? 0.0 : im * scale);
  }
}

void ray_light_coefficients(const SphericalHarmonics& d, const LightFrame& frame, Vec3 e_c, Vec3 v,
                            std::vector<cplx>& out, CircleWorkspace& ws) {
  circle_coefficients(d, frame.local(e_c), frame.local(v), out, ws);
}

}  // namespace haze::airlight
