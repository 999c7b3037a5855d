#pragma once
// Distributions defined piecewise in the cosine, and the segment integral for them
// (issue "airlight at high order", item 3: a compact spot pays for its cone edge with a split,
// not with polynomial order).
//
// A PiecewiseCosine is f(x) = p_j(x) for x in [from_j, to_j], and 0 where no piece covers x.
// The pieces are sorted and do not overlap. A single CosinePolynomial is one piece on [-1, 1].
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "haze/airlight/cosine_polynomial.hpp"
#include "haze/airlight/method.hpp"

namespace haze::airlight {

struct CosinePiece {
  double from = -1;  // lower end of the piece's cosine range, ≥ -1
  double to = 1;     // upper end, ≤ 1, > from
  CosinePolynomial poly;
};

class PiecewiseCosine {
 public:
  // The whole range [-1, 1] covered by one polynomial.
  PiecewiseCosine(CosinePolynomial p = CosinePolynomial());  // NOLINT: implicit on purpose
  // Pieces sorted by `from`, non-overlapping, each inside [-1, 1] with from < to. Throws
  // std::invalid_argument naming the offending piece otherwise.
  static PiecewiseCosine from_pieces(std::vector<CosinePiece> pieces);

  const std::vector<CosinePiece>& pieces() const { return m_pieces; }
  // True for one piece covering [-1, 1] (the plain polynomial case).
  bool is_polynomial() const;
  // Highest order among the pieces.
  int order() const;
  // f(x); 0 outside every piece. At a shared breakpoint the upper piece's value.
  double operator()(double x) const;
  // max |f| over the pieces (each piece's maximum over its own range).
  double max_abs() const;
  // Index of the piece containing x, or -1.
  int piece_at(double x) const;

 private:
  std::vector<CosinePiece> m_pieces;
};

namespace distribution {
// ς^n on [cutoff, 1] and 0 below (n ≥ 0; cutoff in [-1, 1)). cutoff = 0 is the one-sided spot
// max(ς, 0)^n; cutoff = cos(half-angle) a sharp cone.
PiecewiseCosine compact_spot(int n, double cutoff);
}  // namespace distribution

// The segment integral for piecewise phase functions and light distributions: splits
// [t0, t1] where the ray crosses a breakpoint of D (a cone about the light's axis: the roots of
// a quadratic in t, at most two per cone) or of Φ (a single point per μ breakpoint) and
// evaluates the underlying method on each piece. With two plain polynomials it is the
// underlying method itself.
class PiecewiseMethod {
 public:
  // Over the closed form (ClosedFormMethod).
  PiecewiseMethod();
  // With a caller-supplied factory of the underlying method (one instance per piece pair);
  // haze::methods::make_piecewise_method makes one from a method name.
  explicit PiecewiseMethod(std::function<std::unique_ptr<SegmentMethod>()> factory);
  std::string name() const { return m_name; }
  // Per-(ray, light) setup; phase and distribution need not outlive the call.
  void prepare(const RayLightGeometry& geometry, const PiecewiseCosine& phase,
               const PiecewiseCosine& distribution);
  // A(t0, t1) as SegmentMethod::evaluate, summed over the pieces the segment crosses.
  double evaluate(double sigma_t, double t0, double t1);
  // Batched form (all spans the same length): out[i] = evaluate(sigma_t[i], t0[i], t1[i]),
  // typically the colour channels times the ray's lit intervals. For plain polynomials on the
  // closed form this is one SIMD ClosedFormMethod::evaluate_batch (batch.hpp: equal to
  // evaluate() up to rounding); otherwise a loop over evaluate(). last_pieces() is not updated.
  void evaluate_batch(std::span<const double> sigma_t, std::span<const double> t0,
                      std::span<const double> t1, std::span<double> out);
  // Number of sub-intervals with a non-zero piece in the last evaluate() (for statistics).
  int last_pieces() const { return m_last_pieces; }

 private:
  std::string m_name;
  std::function<std::unique_ptr<SegmentMethod>()> m_factory;
  RayLightGeometry m_geometry;
  // The pieces' cosine ranges of the last prepare() (copied: the arguments may be temporaries).
  std::vector<std::pair<double, double>> m_phase_ranges, m_distribution_ranges;
  bool m_plain = true;  // both plain polynomials: no splitting
  std::vector<std::unique_ptr<SegmentMethod>> m_methods;  // per (phase piece, light piece)
  std::vector<double> m_breaks;                           // ray parameters of all crossings
  int m_last_pieces = 0;
};

}  // namespace haze::airlight
