// Piecewise distributions and the split segment integral (see piecewise.hpp).
//
// Crossings. With s = t - x_h and the geometry of paper Table 1, the light-distribution cosine
// along the ray is ς(s) = (h d_c + s d_el)/sqrt(h² + s²) and the phase cosine is
// μ(s) = -s/sqrt(h² + s²). In σ = s/h:
//   ς = c  ⇔  (d_el² - c²) σ² + 2 d_c d_el σ + (d_c² - c²) = 0  and  sign(d_c + σ d_el) = sign(c),
// whose discriminant is c² (d_el² + d_c² - c²): a cone is crossed at most twice, touched once
// (tangent ray) or never (|c| > sqrt(d_el² + d_c²)). The roots are formed with the stable
// quadratic formula, so t = x_h + h σ keeps its relative precision even far from x_h.
//   μ = c  ⇔  σ = -c / sqrt(1 - c²): one point.
#include "haze/airlight/piecewise.hpp"

#include "haze/airlight/closed_form.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <stdexcept>

namespace haze::airlight {

PiecewiseCosine::PiecewiseCosine(CosinePolynomial p) { m_pieces.push_back({-1.0, 1.0, std::move(p)}); }

PiecewiseCosine PiecewiseCosine::from_pieces(std::vector<CosinePiece> pieces) {
  if (pieces.empty()) throw std::invalid_argument("a piecewise distribution needs at least one piece");
  for (std::size_t i = 0; i < pieces.size(); ++i) {
    const auto& p = pieces[i];
    if (!(p.from >= -1 && p.to <= 1 && p.from < p.to))
      throw std::invalid_argument("piece " + std::to_string(i) + ": expected -1 ≤ from < to ≤ 1");
    if (i > 0 && p.from < pieces[i - 1].to)
      throw std::invalid_argument("piece " + std::to_string(i) +
                                  ": pieces must be sorted by 'from' and must not overlap");
  }
  PiecewiseCosine r;
  r.m_pieces = std::move(pieces);
  return r;
}

bool PiecewiseCosine::is_polynomial() const {
  return m_pieces.size() == 1 && m_pieces[0].from <= -1 && m_pieces[0].to >= 1;
}

int PiecewiseCosine::order() const {
  int n = 0;
  for (const auto& p : m_pieces) n = std::max(n, p.poly.order());
  return n;
}

int PiecewiseCosine::piece_at(double x) const {
  // The upper piece wins at a shared breakpoint: search from the top.
  for (int i = static_cast<int>(m_pieces.size()) - 1; i >= 0; --i)
    if (x >= m_pieces[i].from && x <= m_pieces[i].to) return i;
  return -1;
}

double PiecewiseCosine::operator()(double x) const {
  const int i = piece_at(x);
  return i < 0 ? 0.0 : m_pieces[i].poly(x);
}

double PiecewiseCosine::max_abs() const {
  double m = 0;
  for (const auto& p : m_pieces) {
    if (p.from <= -1 && p.to >= 1) {
      m = std::max(m, p.poly.max_abs());
      continue;
    }
    // Dense sampling of the piece's own range plus its ends, then a golden-section polish of
    // the best sample (the maximum of a polynomial on an interval).
    const int n = 64 * (p.poly.order() + 2);
    double best_x = p.from, best = std::abs(p.poly(p.from));
    for (int j = 1; j <= n; ++j) {
      const double x = p.from + (p.to - p.from) * j / n;
      const double v = std::abs(p.poly(x));
      if (v > best) best = v, best_x = x;
    }
    double a = std::max(p.from, best_x - (p.to - p.from) / n);
    double b = std::min(p.to, best_x + (p.to - p.from) / n);
    const double g = 0.5 * (std::sqrt(5.0) - 1);
    for (int it = 0; it < 60; ++it) {
      const double x1 = b - g * (b - a), x2 = a + g * (b - a);
      if (std::abs(p.poly(x1)) > std::abs(p.poly(x2))) b = x2; else a = x1;
    }
    best = std::max(best, std::abs(p.poly(0.5 * (a + b))));
    m = std::max(m, best);
  }
  return m;
}

namespace distribution {
PiecewiseCosine compact_spot(int n, double cutoff) {
  if (n < 0) throw std::invalid_argument("compact_spot: the exponent must be ≥ 0");
  if (!(cutoff >= -1 && cutoff < 1)) throw std::invalid_argument("compact_spot: expected -1 ≤ cutoff < 1");
  std::vector<double> p(n + 1, 0.0);
  p[n] = 1;
  return PiecewiseCosine::from_pieces({{cutoff, 1.0, CosinePolynomial::from_power(p)}});
}
}  // namespace distribution

PiecewiseMethod::PiecewiseMethod()
    : PiecewiseMethod([] { return std::make_unique<ClosedFormMethod>(); }) {}

PiecewiseMethod::PiecewiseMethod(std::function<std::unique_ptr<SegmentMethod>()> factory)
    : m_factory(std::move(factory)) {
  m_methods.push_back(m_factory());
  m_name = m_methods.front()->name();
}

namespace {

// Index of the range containing x (the upper one at a shared breakpoint), or -1; as
// PiecewiseCosine::piece_at.
int range_at(const std::vector<std::pair<double, double>>& ranges, double x) {
  for (int i = static_cast<int>(ranges.size()) - 1; i >= 0; --i)
    if (x >= ranges[i].first && x <= ranges[i].second) return i;
  return -1;
}

// Appends the σ = s/h at which the ray crosses the cone ς = c.
void cone_crossings(double d_el, double d_c, double c, std::vector<double>& sigma) {
  const double a = d_el * d_el - c * c, b = d_c * d_el, k = d_c * d_c - c * c;
  const double rho2 = d_el * d_el + d_c * d_c;
  if (c * c > rho2) return;  // the cone is never reached
  const double root = std::abs(c) * std::sqrt(std::max(0.0, rho2 - c * c));  // sqrt(b² - a k)
  auto keep = [&](double s) {
    if (std::isfinite(s) && (c == 0 || (d_c + s * d_el) * c >= 0)) sigma.push_back(s);
  };
  if (a == 0) {
    if (b != 0) keep(-k / (2 * b));
    return;
  }
  const double q = -(b + std::copysign(root, b));
  if (q != 0) {
    keep(q / a);
    keep(k / q);
  } else {
    keep(0.0);  // b = 0 and a tangent: the double root σ = 0
  }
}

}  // namespace

void PiecewiseMethod::prepare(const RayLightGeometry& g, const PiecewiseCosine& phase,
                              const PiecewiseCosine& distribution) {
  m_geometry = g;
  m_plain = phase.is_polynomial() && distribution.is_polynomial();
  m_phase_ranges.clear();
  for (const auto& p : phase.pieces()) m_phase_ranges.emplace_back(p.from, p.to);
  m_distribution_ranges.clear();
  for (const auto& p : distribution.pieces()) m_distribution_ranges.emplace_back(p.from, p.to);
  const std::size_t np = phase.pieces().size(), nd = distribution.pieces().size();
  while (m_methods.size() < np * nd) m_methods.push_back(m_factory());
  for (std::size_t i = 0; i < np; ++i)
    for (std::size_t j = 0; j < nd; ++j)
      m_methods[i * nd + j]->prepare(g, phase.pieces()[i].poly, distribution.pieces()[j].poly);
  // Crossings along the ray, as ray parameters t.
  m_breaks.clear();
  std::vector<double> sigma;
  for (const auto& p : distribution.pieces())
    for (double c : {p.from, p.to})
      if (c > -1 && c < 1) cone_crossings(g.d_el, g.d_c, c, sigma);
  for (const auto& p : phase.pieces())
    for (double c : {p.from, p.to})
      if (c > -1 && c < 1) sigma.push_back(-c / std::sqrt(1 - c * c));
  for (double s : sigma) m_breaks.push_back(g.x_h + g.h * s);
  std::sort(m_breaks.begin(), m_breaks.end());
  m_breaks.erase(std::unique(m_breaks.begin(), m_breaks.end()), m_breaks.end());
}

double PiecewiseMethod::evaluate(double sigma_t, double t0, double t1) {
  m_last_pieces = 0;
  if (!(t1 > t0)) return 0;
  const std::size_t nd = m_distribution_ranges.size();
  if (m_plain) {
    m_last_pieces = 1;
    return m_methods[0]->evaluate(sigma_t, t0, t1);
  }
  const auto& g = m_geometry;
  double sum = 0, a = t0;
  auto piece = [&](double lo, double hi) {
    if (!(hi > lo)) return;
    // A point strictly inside (lo, hi) decides the pieces: no crossing lies between.
    const double tm = std::isinf(hi) ? lo + 1 + std::abs(lo - g.x_h) + g.h : 0.5 * (lo + hi);
    const double s = tm - g.x_h, d = std::hypot(g.h, s);
    const double varsigma = std::clamp((g.h * g.d_c + s * g.d_el) / d, -1.0, 1.0);
    const double mu = std::clamp(-s / d, -1.0, 1.0);
    const int ip = range_at(m_phase_ranges, mu), id = range_at(m_distribution_ranges, varsigma);
    if (ip < 0 || id < 0) return;
    ++m_last_pieces;
    sum += m_methods[static_cast<std::size_t>(ip) * nd + id]->evaluate(sigma_t, lo, hi);
  };
  for (double b : m_breaks) {
    if (b <= a) continue;
    if (b >= t1) break;
    piece(a, b);
    a = b;
  }
  piece(a, t1);
  return sum;
}

void PiecewiseMethod::evaluate_batch(std::span<const double> sigma_t, std::span<const double> t0,
                                     std::span<const double> t1, std::span<double> out) {
  assert(sigma_t.size() == out.size() && t0.size() == out.size() && t1.size() == out.size() &&
         "evaluate_batch: spans of unequal length");
  if (m_plain) {
    if (auto* closed_form = dynamic_cast<ClosedFormMethod*>(m_methods[0].get())) {
      closed_form->evaluate_batch(sigma_t, t0, t1, out);
      return;
    }
  }
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = evaluate(sigma_t[i], t0[i], t1[i]);
}

}  // namespace haze::airlight
