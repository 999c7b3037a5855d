// The spherical-harmonic fit (method and objective in spherical_fit.hpp).
//
// Notation: y_ij the table relative to its peak, T_m(C) = cos(mC) (m ≥ 0) or sin(|m|C) (m < 0),
// S_l^m the Schmidt functions of airlight/spherical.hpp, so Y_l^m(C, γ) = S_l^|m|(cos γ) T_m(C).
// On the product grid the normal equations of the data term are
//   A_(lm),(l'm') = (1/4π) [Σ_i wc_i T_m(C_i) T_m'(C_i)] · [Σ_j wg_j S_l^|m|(γ_j) S_l'^|m'|(γ_j)],
//   b_(lm)       = (1/4π) Σ_j wg_j S_l^|m|(γ_j) [Σ_i wc_i T_m(C_i) y_ij],
// products of small sums. The C factor is diagonal for planes uniform over the circle (more
// planes than 2N), so A splits into blocks of one m each; for other plane sets the m that the
// C sums couple are grouped (union-find) and solved together.
#include "haze/fit/spherical_fit.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>
#include <stdexcept>
#include <tuple>

#include "haze/airlight/gauss_legendre.hpp"
#include "haze/fit/symmetric.hpp"

namespace haze::fit {

namespace {

constexpr double pi = std::numbers::pi;
constexpr double deg = pi / 180.0;

std::size_t tri(int l, int m) { return static_cast<std::size_t>(l) * (l + 1) / 2 + static_cast<std::size_t>(m); }

// S_l^m(cos γ) for every γ of a list: out[j][tri(l, m)].
std::vector<std::vector<double>> schmidt_table(int n, const std::vector<double>& gamma_rad) {
  std::vector<std::vector<double>> out(gamma_rad.size(), std::vector<double>(tri(n, n) + 1));
  for (std::size_t j = 0; j < gamma_rad.size(); ++j) {
    const double z = std::cos(gamma_rad[j]), s = std::sin(gamma_rad[j]);
    airlight::schmidt_legendre_reduced(n, z, out[j]);
    for (int m = 1; m <= n; ++m) {
      const double sm = std::pow(s, m);
      for (int l = m; l <= n; ++l) out[j][tri(l, m)] *= sm;
    }
  }
  return out;
}

// T_m(C) for m = −n..n: out[m + n][i].
std::vector<std::vector<double>> azimuth_table(int n, const std::vector<double>& c_rad) {
  std::vector<std::vector<double>> out(2 * n + 1, std::vector<double>(c_rad.size()));
  for (int m = -n; m <= n; ++m)
    for (std::size_t i = 0; i < c_rad.size(); ++i)
      out[m + n][i] = m >= 0 ? std::cos(m * c_rad[i]) : std::sin(-m * c_rad[i]);
  return out;
}

// D on a product grid: out[i][j] for planes i and angles j, from the tables above.
void evaluate_grid(const std::vector<double>& a, int n, const std::vector<std::vector<double>>& st,
                   const std::vector<std::vector<double>>& tt, int tn, std::vector<std::vector<double>>& out) {
  const std::size_t ng = st.size(), nc = tt.empty() ? 0 : tt[0].size();
  std::vector<double> f((2 * n + 1) * ng, 0.0);  // F_m(γ_j) = Σ_l a_lm S_l^|m|
  for (std::size_t j = 0; j < ng; ++j)
    for (int l = 0; l <= n; ++l)
      for (int m = -l; m <= l; ++m)
        f[(m + n) * ng + j] += a[airlight::SphericalHarmonics::index(l, m)] * st[j][tri(l, std::abs(m))];
  out.assign(nc, std::vector<double>(ng, 0.0));
  for (int m = -n; m <= n; ++m) {
    const double* fm = f.data() + (m + n) * ng;
    const std::vector<double>& t = tt[m + tn];
    for (std::size_t i = 0; i < nc; ++i) {
      const double ti = t[i];
      double* o = out[i].data();
      for (std::size_t j = 0; j < ng; ++j) o[j] += fm[j] * ti;
    }
  }
}

// Everything of a grid that does not depend on the degree, at the highest degree considered.
struct Prepared {
  int nmax = 0;
  int mmax = 0;  // highest |m| fitted: fewer than half the number of planes
  std::size_t nc = 0, ng = 0;
  std::vector<double> c_rad, g_rad, wc, wg;
  std::vector<std::vector<double>> y;   // relative to the peak
  std::vector<std::vector<double>> st;  // S at the grid's γ
  std::vector<std::vector<double>> tt;  // T at the grid's C
  std::vector<std::vector<double>> gc;  // Σ wc T_m T_m' (2nmax+1)²
  std::vector<std::vector<double>> bc;  // Σ_i wc T_m y_ij: [m + nmax][j]
  std::vector<int> component;           // of each signed m
  std::size_t measured = 0;
  double s = 0;  // Σ w y / 4π
};

int find(std::vector<int>& p, int x) {
  while (p[x] != x) x = p[x] = p[p[x]];
  return x;
}

Prepared prepare(const SphereGrid& g, int nmax, double peak) {
  Prepared p;
  p.nmax = nmax;
  p.nc = g.c_deg.size();
  p.mmax = std::min(nmax, std::max(0, static_cast<int>(p.nc) / 2 - 1));
  p.ng = g.gamma_deg.size();
  for (double c : g.c_deg) p.c_rad.push_back(c * deg);
  for (double t : g.gamma_deg) p.g_rad.push_back(t * deg);
  p.wc = g.wc;
  p.wg = g.wg;
  p.y.assign(p.nc, std::vector<double>(p.ng));
  double integral = 0;
  for (std::size_t i = 0; i < p.nc; ++i)
    for (std::size_t j = 0; j < p.ng; ++j) {
      p.y[i][j] = g.value[i][j] / peak;
      integral += p.wc[i] * p.wg[j] * p.y[i][j];
      if (g.plane_measured[i] && g.gamma_measured[j]) ++p.measured;
    }
  p.s = integral / (4 * pi);
  p.st = schmidt_table(nmax, p.g_rad);
  p.tt = azimuth_table(nmax, p.c_rad);
  const int nm = 2 * nmax + 1;
  p.gc.assign(nm, std::vector<double>(nm, 0.0));
  for (int u = 0; u < nm; ++u)
    for (int v = u; v < nm; ++v) {
      double sum = 0;
      for (std::size_t i = 0; i < p.nc; ++i) sum += p.wc[i] * p.tt[u][i] * p.tt[v][i];
      p.gc[u][v] = p.gc[v][u] = sum;
    }
  p.bc.assign(nm, std::vector<double>(p.ng, 0.0));
  for (int u = 0; u < nm; ++u)
    for (std::size_t i = 0; i < p.nc; ++i)
      for (std::size_t j = 0; j < p.ng; ++j) p.bc[u][j] += p.wc[i] * p.tt[u][i] * p.y[i][j];
  // Components of the m that the plane sums couple.
  std::vector<int> parent(nm);
  std::iota(parent.begin(), parent.end(), 0);
  for (int u = nmax - p.mmax; u <= nmax + p.mmax; ++u)
    for (int v = u + 1; v <= nmax + p.mmax; ++v)
      if (std::abs(p.gc[u][v]) > 1e-12 * 2 * pi) parent[find(parent, u)] = find(parent, v);
  p.component.resize(nm);
  for (int u = 0; u < nm; ++u) p.component[u] = find(parent, u);
  return p;
}

// The unknowns of degree n: every (l, m) with 1 ≤ l ≤ n, in SphericalHarmonics::index order
// minus the fixed a_00.
struct Unknowns {
  std::vector<int> l, m;
};
Unknowns unknowns(int n, int mmax) {
  Unknowns u;
  for (int l = 1; l <= n; ++l)
    for (int m = -std::min(l, mmax); m <= std::min(l, mmax); ++m) {
      u.l.push_back(l);
      u.m.push_back(m);
    }
  return u;
}

double gram(const Prepared& p, int l1, int m1, int l2, int m2) {
  const double c = p.gc[m1 + p.nmax][m2 + p.nmax];
  if (c == 0) return 0;
  double sum = 0;
  const std::size_t k1 = tri(l1, std::abs(m1)), k2 = tri(l2, std::abs(m2));
  for (std::size_t j = 0; j < p.ng; ++j) sum += p.wg[j] * p.st[j][k1] * p.st[j][k2];
  return c * sum / (4 * pi);
}

double rhs(const Prepared& p, int l, int m) {
  double sum = 0;
  const std::size_t k = tri(l, std::abs(m));
  for (std::size_t j = 0; j < p.ng; ++j) sum += p.wg[j] * p.st[j][k] * p.bc[m + p.nmax][j];
  return sum / (4 * pi);
}

// The data term's normal equations at degree n (dense P × P; blocks of uncoupled m are zero).
void normal_equations(const Prepared& p, int n, const Unknowns& u, Eigen::MatrixXd& a, Eigen::VectorXd& b) {
  const Eigen::Index np = static_cast<Eigen::Index>(u.l.size());
  a.setZero(np, np);
  b.resize(np);
  for (Eigen::Index r = 0; r < np; ++r) {
    b(r) = rhs(p, u.l[r], u.m[r]) - gram(p, u.l[r], u.m[r], 0, 0) * p.s;
    for (Eigen::Index c = r; c < np; ++c) {
      if (p.component[u.m[r] + p.nmax] != p.component[u.m[c] + p.nmax]) continue;
      a(r, c) = a(c, r) = gram(p, u.l[r], u.m[r], u.l[c], u.m[c]);
    }
  }
  (void)n;
}

// Solves a x = b for symmetric positive (semi)definite a: Cholesky with a ridge of 1e-13 of the
// largest diagonal (a degree the grid barely resolves), LDLT if that fails.
Eigen::VectorXd solve_spd(const Eigen::MatrixXd& a, const Eigen::VectorXd& b) {
  if (a.rows() == 0) return Eigen::VectorXd();
  Eigen::MatrixXd r = a;
  const double ridge = 1e-13 * a.diagonal().cwiseAbs().maxCoeff();
  r.diagonal().array() += ridge;
  Eigen::LLT<Eigen::MatrixXd> llt(r);
  if (llt.info() == Eigen::Success) return llt.solve(b);
  return r.ldlt().solve(b);
}

// Block solve of the unpenalised problem (blocks by component).
Eigen::VectorXd solve_blocks(const Prepared& p, const Unknowns& u, const Eigen::MatrixXd& a, const Eigen::VectorXd& b) {
  Eigen::VectorXd x = Eigen::VectorXd::Zero(b.size());
  std::vector<int> comps(p.component.begin(), p.component.end());
  std::sort(comps.begin(), comps.end());
  comps.erase(std::unique(comps.begin(), comps.end()), comps.end());
  for (int c : comps) {
    std::vector<Eigen::Index> idx;
    for (Eigen::Index r = 0; r < b.size(); ++r)
      if (p.component[u.m[r] + p.nmax] == c) idx.push_back(r);
    if (idx.empty()) continue;
    const Eigen::Index k = static_cast<Eigen::Index>(idx.size());
    Eigen::MatrixXd ab(k, k);
    Eigen::VectorXd bb(k);
    for (Eigen::Index r = 0; r < k; ++r) {
      bb(r) = b(idx[r]);
      for (Eigen::Index q = 0; q < k; ++q) ab(r, q) = a(idx[r], idx[q]);
    }
    const Eigen::VectorXd xb = solve_spd(ab, bb);
    for (Eigen::Index r = 0; r < k; ++r) x(idx[r]) = xb(r);
  }
  return x;
}

std::vector<double> full_coefficients(int n, const Unknowns& u, const Eigen::VectorXd& x, double s) {
  std::vector<double> a(static_cast<std::size_t>(n + 1) * (n + 1), 0.0);
  a[0] = s;
  for (std::size_t r = 0; r < u.l.size(); ++r)
    a[airlight::SphericalHarmonics::index(u.l[r], u.m[r])] = x(static_cast<Eigen::Index>(r));
  return a;
}

struct Errors {
  double rms = 0, max = 0, max_c = 0, max_g = 0;
};

Errors data_errors(const Prepared& p, const SphereGrid& g, const std::vector<double>& a, int n) {
  std::vector<std::vector<double>> d;
  evaluate_grid(a, n, p.st, p.tt, p.nmax, d);
  Errors e;
  double sum = 0;
  for (std::size_t i = 0; i < p.nc; ++i)
    for (std::size_t j = 0; j < p.ng; ++j) {
      const double r = std::abs(d[i][j] - p.y[i][j]);
      if (g.plane_measured[i] && g.gamma_measured[j]) sum += r * r;
      if (r > e.max) {
        e.max = r;
        e.max_c = g.c_deg[i];
        e.max_g = g.gamma_deg[j];
      }
    }
  e.rms = std::sqrt(sum / static_cast<double>(std::max<std::size_t>(p.measured, 1)));
  return e;
}

// The verification grid of degree n and its tables.
struct Verify {
  std::vector<double> c_rad, g_rad;
  std::vector<std::vector<double>> st, tt;
};
Verify verification_grid(int n, int density) {
  Verify v;
  const int ng = density * (n + 1) + 1, nc = 2 * density * (n + 1);
  for (int j = 0; j < ng; ++j) v.g_rad.push_back(pi * j / (ng - 1));
  for (int i = 0; i < nc; ++i) v.c_rad.push_back(2 * pi * i / nc);
  v.st = schmidt_table(n, v.g_rad);
  v.tt = azimuth_table(n, v.c_rad);
  return v;
}

// The minimum of D: the fine verification grid, then the 64 lowest grid local minima (8
// neighbours, periodic in C) below 1e-3 of the peak, each refined by a compass search in (γ, C) from the grid
// spacing down to 1e-7 of it, with the direct evaluator (so dips between grid points count).
double refined_minimum(const std::vector<double>& coeff, int n, const Verify& v, std::vector<std::vector<double>>& d) {
  evaluate_grid(coeff, n, v.st, v.tt, n, d);
  const std::size_t nc = v.c_rad.size(), ng = v.g_rad.size();
  double minimum = 1e300;
  for (const auto& row : d)
    for (double val : row) minimum = std::min(minimum, val);
  const airlight::SphericalHarmonics sh = airlight::SphericalHarmonics::from_coefficients(coeff);
  const double h0 = pi / static_cast<double>(ng - 1);
  std::vector<std::tuple<double, std::size_t, std::size_t>> candidates;
  for (std::size_t i = 0; i < nc; ++i)
    for (std::size_t j = 0; j < ng; ++j) {
      const double val = d[i][j];
      if (val > 1e-3) continue;
      bool local = true;
      for (int di = -1; di <= 1 && local; ++di)
        for (int dj = -1; dj <= 1; ++dj) {
          if ((di == 0 && dj == 0) || (j == 0 && dj < 0) || (j + 1 == ng && dj > 0)) continue;
          const std::size_t ii = (i + nc + static_cast<std::size_t>(di + 1) - 1) % nc;
          if (d[ii][j + dj] < val) {
            local = false;
            break;
          }
        }
      if (local) candidates.emplace_back(val, i, j);
    }
  // The 64 lowest local minima (a dark region has thousands of near-zero ones).
  std::sort(candidates.begin(), candidates.end());
  if (candidates.size() > 64) candidates.resize(64);
  for (const auto& [val, i, j] : candidates) {
    {
      double gam = v.g_rad[j], cc = v.c_rad[i], best = val, h = h0;
      while (h > 1e-7 * h0) {
        bool moved = false;
        for (const auto& [dg, dc] : {std::pair{h, 0.0}, std::pair{-h, 0.0}, std::pair{0.0, h}, std::pair{0.0, -h}}) {
          const double g2 = std::clamp(gam + dg, 0.0, pi), c2 = cc + dc;
          const double f = sh.at_angles(g2, c2);
          if (f < best) {
            best = f;
            gam = g2;
            cc = c2;
            moved = true;
            break;
          }
        }
        if (!moved) h *= 0.5;
      }
      minimum = std::min(minimum, best);
    }
  }
  return minimum;
}

struct Constrained {
  std::vector<double> a;  // relative to the peak, a_00 = s
  double min_before = 0, min_after = 0;
  Errors err;
};

Constrained fit_degree(const Prepared& p, const SphereGrid& g, int n, double stop) {
  const Unknowns u = unknowns(n, p.mmax);
  Eigen::MatrixXd a;
  Eigen::VectorXd b;
  normal_equations(p, n, u, a, b);
  Eigen::VectorXd x = solve_blocks(p, u, a, b);
  // Penalty points on a grid of spacing π/(2(N+1)); the minimum is then checked on one twice as
  // fine (π/(4(N+1))), which is what min_before_lift reports and the lift uses.
  const Verify v = verification_grid(n, 4);
  const Verify fine = verification_grid(n, 4);
  const double kgrid = static_cast<double>(v.c_rad.size() * v.g_rad.size());
  const Eigen::Index np = b.size();
  std::vector<std::vector<double>> d;
  std::vector<double> coeff = full_coefficients(n, u, x, p.s);
  // The penalty counts min(0, D)² at the verification points: each solve penalises the points
  // where the current iterate is negative, and the set is updated until it no longer changes
  // (a semismooth Newton iteration on the piecewise-quadratic objective); then λ grows.
  auto negative_set = [&](double& minimum) {
    evaluate_grid(coeff, n, v.st, v.tt, n, d);
    minimum = 1e300;
    std::vector<std::pair<std::size_t, std::size_t>> set;
    for (std::size_t i = 0; i < v.c_rad.size(); ++i)
      for (std::size_t j = 0; j < v.g_rad.size(); ++j) {
        minimum = std::min(minimum, d[i][j]);
        if (d[i][j] < 0) set.emplace_back(i, j);
      }
    return set;
  };
  double minimum = 0;
  std::vector<std::pair<std::size_t, std::size_t>> set = negative_set(minimum);
  std::vector<double> rows;
  // The objective at λ (up to a constant), from the grid values d of the current coefficients.
  auto objective = [&](const Eigen::VectorXd& xs, double mu) {
    double pen = 0;
    for (const auto& row : d)
      for (double val : row)
        if (val < 0) pen += val * val;
    return 0.5 * xs.dot(a * xs) - b.dot(xs) + 0.5 * mu * pen;
  };
  for (double lambda = 1e4; lambda <= 1e10 * 1.0001 && minimum < -stop; lambda *= 100) {
    const double mu = lambda / kgrid;
    double f_old = objective(x, mu);
    for (int it = 0; it < 12 && !set.empty(); ++it) {
      // Newton step of the piecewise-quadratic objective with the current negative set.
      const Eigen::Index k = static_cast<Eigen::Index>(set.size());
      rows.assign(static_cast<std::size_t>(k) * static_cast<std::size_t>(np), 0.0);
      for (Eigen::Index q = 0; q < k; ++q) {
        const auto [i, j] = set[q];
        for (Eigen::Index r = 0; r < np; ++r)
          rows[q * np + r] = v.st[j][tri(u.l[r], std::abs(u.m[r]))] * v.tt[u.m[r] + n][i];
      }
      const Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> ym(rows.data(), k, np);
      // Penalty residuals sqrt(μ)(Y_k·x + s): the fixed a_00 = s contributes s·Y_00 = s.
      Eigen::MatrixXd m = a;
      m.noalias() += mu * (ym.transpose() * ym);
      const Eigen::VectorXd target = solve_spd(m, b - mu * p.s * (ym.transpose() * Eigen::VectorXd::Ones(k)));
      // Backtracking on the objective (convex, C¹): the full step unless it does not decrease.
      const Eigen::VectorXd step = target - x;
      double t = 1, f_new = 0;
      Eigen::VectorXd trial;
      for (int ls = 0; ls < 20; ++ls, t *= 0.5) {
        trial = x + t * step;
        coeff = full_coefficients(n, u, trial, p.s);
        evaluate_grid(coeff, n, v.st, v.tt, n, d);
        f_new = objective(trial, mu);
        if (f_new <= f_old) break;
      }
      const double change = (t * step).cwiseAbs().maxCoeff();
      x = trial;
      f_old = f_new;
      const auto previous = set;
      set = negative_set(minimum);
      if (set == previous || change < 1e-12 || minimum >= -stop) break;
    }
  }
  Constrained c;
  minimum = refined_minimum(coeff, n, fine, d);
  c.min_before = minimum;
  if (minimum < 0) {
    // Lift: D ← (D + |m|)·s/(s + |m|) keeps a_00 = s and the flux.
    const double f = p.s / (p.s - minimum);
    for (std::size_t k = 1; k < coeff.size(); ++k) coeff[k] *= f;
    c.min_after = refined_minimum(coeff, n, fine, d);
  } else {
    c.min_after = minimum;
  }
  c.a = coeff;
  c.err = data_errors(p, g, coeff, n);
  return c;
}

// Expansion in the native frame of a type B/A grid carried into the light frame: D evaluated at
// a product quadrature of the light frame exact to degree 2n (Gauss–Legendre in cos γ, 2n + 2
// uniform planes) and projected, a_lm = (2l+1)/(4π) ∫ D Y_l^m dω.
std::vector<double> to_light_frame(const std::vector<double>& native, int n, PhotometricType type) {
  if (type == PhotometricType::c) return native;
  const airlight::SphericalHarmonics d = airlight::SphericalHarmonics::from_coefficients(native);
  const auto& rule = airlight::gauss_legendre(n + 1);
  const int nc = 2 * n + 2;
  std::vector<double> out(native.size(), 0.0), q(tri(n, n) + 1);
  for (std::size_t j = 0; j < rule.nodes.size(); ++j) {
    const double z = rule.nodes[j], s = std::sqrt(std::max(0.0, 1 - z * z));
    airlight::schmidt_legendre_reduced(n, z, q);
    for (int i = 0; i < nc; ++i) {
      const double c = 2 * pi * i / nc;
      const Vec3 w{s * std::cos(c), s * std::sin(c), z};  // light frame (x = H+90 / C0, y, z = axis)
      // Native components (x', y', z') = (e0, e90, polar axis) · w.
      const Vec3 nat = type == PhotometricType::b ? Vec3{w.z, w.y, w.x} : Vec3{w.z, w.x, w.y};
      const double f = d(nat) * rule.weights[j] * 2 * pi / nc;
      double sm = 1;
      for (int m = 0; m <= n; ++m) {
        for (int l = m; l <= n; ++l) {
          const double y = q[tri(l, m)] * sm * f * (2 * l + 1) / (4 * pi);
          out[airlight::SphericalHarmonics::index(l, m)] += y * std::cos(m * c);
          if (m > 0) out[airlight::SphericalHarmonics::index(l, -m)] += y * std::sin(m * c);
        }
        sm *= s;
      }
    }
  }
  return out;
}

}  // namespace

Vec3 grid_direction(PhotometricType type, double c_deg, double gamma_deg) {
  const double c = c_deg * deg, g = gamma_deg * deg;
  const Vec3 nat{std::sin(g) * std::cos(c), std::sin(g) * std::sin(c), std::cos(g)};
  // Native (x', y', z') = (e0, e90, polar): B (z, y, x), A (z, x, y) in light components.
  if (type == PhotometricType::b) return {nat.z, nat.y, nat.x};
  if (type == PhotometricType::a) return {nat.y, nat.z, nat.x};
  return nat;
}

SphereGrid sphere_grid(const Photometry& p) {
  SphereGrid g;
  g.type = p.type;
  // γ nodes and weights as the symmetric model's (implied zeros to [0°, 180°]).
  const SymmetricProfile avg = azimuthal_average(p);
  g.gamma_deg = avg.theta_deg;
  g.gamma_measured = avg.measured;
  g.wg = solid_angle_weights(avg);
  for (double& w : g.wg) w /= 2 * pi;
  std::size_t first = 0;
  while (first < g.gamma_measured.size() && !g.gamma_measured[first]) ++first;
  auto plane_values = [&](const std::vector<double>& file) {
    std::vector<double> v(g.gamma_deg.size(), 0.0);
    for (std::size_t j = 0; j < file.size(); ++j) v[first + j] = file[j];
    return v;
  };
  if (p.c_deg.size() == 1) {
    const int nc = 2 * max_spherical_degree + 2;
    for (int i = 0; i < nc; ++i) {
      g.c_deg.push_back(360.0 * i / nc);
      g.value.push_back(plane_values(p.intensity_cd[0]));
      g.plane_measured.push_back(1);
    }
  } else {
    g.c_deg = p.c_deg;
    for (std::size_t i = 0; i < p.c_deg.size(); ++i) {
      g.value.push_back(plane_values(p.intensity_cd[i]));
      g.plane_measured.push_back(p.plane_measured.empty() ? 1 : p.plane_measured[i]);
    }
  }
  const std::size_t nc = g.c_deg.size();
  g.wc.assign(nc, 2 * pi);
  if (nc > 1)
    for (std::size_t i = 0; i < nc; ++i) {
      const double prev = i == 0 ? g.c_deg[nc - 1] - 360.0 : g.c_deg[i - 1];
      const double next = i + 1 == nc ? g.c_deg[0] + 360.0 : g.c_deg[i + 1];
      g.wc[i] = (next - prev) / 2.0 * deg;
    }
  return g;
}

SphericalFitResult fit_spherical(const SphereGrid& g, const FitOptions& o) {
  SphericalFitResult r;
  for (const auto& plane : g.value)
    for (double v : plane) r.peak = std::max(r.peak, v);
  if (!(r.peak > 0)) throw std::invalid_argument("the profile is zero everywhere");
  // The highest degree the grid resolves: more angles than N (the azimuthal order is capped
  // separately, below half the number of planes).
  const int by_angles = static_cast<int>(g.gamma_deg.size()) - 1;
  const int cap = std::max(0, std::min(max_spherical_degree, by_angles));
  if (o.order > cap)
    throw std::invalid_argument("degree " + std::to_string(o.order) + " is above what the grid resolves (" +
                                std::to_string(cap) + ": " + std::to_string(g.gamma_deg.size()) +
                                " angles, at most " + std::to_string(max_spherical_degree) + ")");
  const int nmax = o.order >= 0 ? o.order : std::min(cap, std::max(0, o.max_order));
  const Prepared p = prepare(g, nmax, r.peak);
  r.data_integral = p.s * 4 * pi * r.peak;

  // The penalty stops once the minimum is above −1% of the minimum tolerance (1e-5 of the peak
  // by default); the lift removes the rest at that cost.
  const double stop = std::max(1e-9, 0.01 * o.min_tolerance);
  auto passes = [&](const Constrained& c) {
    return c.err.rms <= o.tolerance && c.min_before >= -o.min_tolerance;
  };
  Constrained best;
  int degree = nmax;
  if (o.order >= 0) {
    best = fit_degree(p, g, o.order, stop);
    r.degrees_tried.push_back(o.order);
    r.met_tolerance = false;
  } else {
    // Unconstrained fits: the first degree whose RMS meets the tolerance.
    int n0 = nmax;
    for (int n = 0; n <= nmax; ++n) {
      const Unknowns u = unknowns(n, p.mmax);
      Eigen::MatrixXd a;
      Eigen::VectorXd b;
      normal_equations(p, n, u, a, b);
      const std::vector<double> coeff = full_coefficients(n, u, solve_blocks(p, u, a, b), p.s);
      if (data_errors(p, g, coeff, n).rms <= o.tolerance) {
        n0 = n;
        break;
      }
    }
    // n0, n0+1, n0+2, n0+4, ... until one passes, then bisect the gap.
    int fail = n0 - 1, step = 1, n = n0;
    bool found = false;
    while (true) {
      Constrained c = fit_degree(p, g, n, stop);
      r.degrees_tried.push_back(n);
      if (passes(c)) {
        best = std::move(c);
        degree = n;
        found = true;
        break;
      }
      fail = n;
      if (n == nmax) {
        best = std::move(c);
        degree = n;
        break;
      }
      n = std::min(nmax, n + step);
      step *= 2;
    }
    while (found && degree - fail > 1) {
      const int mid = (degree + fail) / 2;
      Constrained c = fit_degree(p, g, mid, stop);
      r.degrees_tried.push_back(mid);
      if (passes(c)) {
        best = std::move(c);
        degree = mid;
      } else {
        fail = mid;
      }
    }
    r.met_tolerance = found;
  }
  if (o.order >= 0) degree = o.order;
  r.degree = degree;
  r.min_before_lift = best.min_before;
  r.min_over_peak = best.min_after;
  // Into the light frame, with a_00 = 1 and the scale in cd.
  std::vector<double> a = to_light_frame(best.a, degree, g.type);
  const double s = a[0];
  for (double& v : a) v /= s;
  r.shape = airlight::SphericalHarmonics::from_coefficients(a);
  r.scale = s * r.peak;
  // Errors of what is written: the light-frame expansion at every node's direction.
  double sum = 0;
  std::size_t count = 0;
  r.max_error = 0;
  for (std::size_t i = 0; i < g.c_deg.size(); ++i)
    for (std::size_t j = 0; j < g.gamma_deg.size(); ++j) {
      const double f = r.scale * r.shape(grid_direction(g.type, g.c_deg[i], g.gamma_deg[j]));
      const double e = std::abs(f - g.value[i][j]) / r.peak;
      if (g.plane_measured[i] && g.gamma_measured[j]) {
        sum += e * e;
        ++count;
      }
      if (e > r.max_error) {
        r.max_error = e;
        r.max_error_c_deg = g.c_deg[i];
        r.max_error_gamma_deg = g.gamma_deg[j];
      }
    }
  r.rms_error = std::sqrt(sum / static_cast<double>(std::max<std::size_t>(count, 1)));
  if (o.order < 0) r.met_tolerance = r.met_tolerance && r.rms_error <= o.tolerance * (1 + 1e-9);
  // Flux by an independent exact quadrature of the written expansion.
  const auto& rule = airlight::gauss_legendre(degree + 1);
  const int nc = 2 * degree + 2;
  double flux = 0;
  for (std::size_t j = 0; j < rule.nodes.size(); ++j) {
    const double z = rule.nodes[j], sz = std::sqrt(std::max(0.0, 1 - z * z));
    for (int i = 0; i < nc; ++i) {
      const double c = 2 * pi * (i + 0.5) / nc;
      flux += rule.weights[j] * (2 * pi / nc) * r.shape(Vec3{sz * std::cos(c), sz * std::sin(c), z});
    }
  }
  flux *= r.scale;
  r.flux_error = (flux - r.data_integral) / r.data_integral;
  return r;
}

}  // namespace haze::fit
