#pragma once
// The seed paper's own closed form (Pegoraro, Schott & Parker, EGSR 2010, eq. 22 with
// eq. 29-30), implemented as printed, in double precision, so that its behaviour can be
// charted against the other methods. It is ill-conditioned by design: the antiderivative of
// eq. 29 is a sum of terms of size ~π·H^q/q! whose difference at the two ends is ~e^{-H v},
// so about 0.43·H·v_a digits are lost (all of them once H·v_a ≳ 37). The derivation of the
// garbled parts (eq. 21, lines 2-3 of eq. 29) is written in paper.cpp.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "haze/airlight/method.hpp"

namespace haze::methods {

using airlight::CosinePolynomial;
using airlight::RayLightGeometry;
using airlight::SegmentMethod;

// E(a, v, j) of eq. 30 from i_0, i_1 (eq. 30's real and imaginary parts of Ei(av + ia)):
// E = (-1)^{⌊j/2⌋} i_{1 - (j mod 2)}, for any integer j (negative j allowed).
double paper_e_function(double i0, double i1, int j);

// The antiderivative of eq. 29, F(v) with F'(v) = e^{av} v^n / (v²+1)^m, for a < 0 (a = -H),
// v ≥ 0 finite, integers m ≥ 1, n ≥ 0. Evaluated literally (Ei from expint_ei), so a
// definite integral F(v_b) - F(v_a) loses ~0.43·|a|·v_a digits. Non-finite when a = 0.
double paper_antiderivative(double a, double v, int m, int n);
// The same without eq. 29's third line (zero in exact arithmetic when n ≤ 2m - 2).
double paper_antiderivative_without_line3(double a, double v, int m, int n);

// lim_{v→+∞} F(v) of eq. 29 for a < 0: the e^{av} terms vanish and Ei(av + ia) → -iπ.
double paper_antiderivative_at_infinity(double a, int m, int n);

// The "paper" SegmentMethod: A(t0, t1) (method.hpp) by eq. 22, with c(n) = 1 and d(n, k) the
// convolution of eq. 17 and eq. 19 weighted by the monomial coefficients c_Φ, c_I (eq. 21,
// see paper.cpp), and the integrals by eq. 29-30. The paper's prefactor e^{κt(x_a - x_h)}
// (extinction measured from the segment start x_a) is multiplied by e^{-σt·t0} to measure
// extinction from the eye (conventions §1).
// Special cases the paper does not treat: t1 ≤ t0 gives 0; t1 = +∞ uses
// paper_antiderivative_at_infinity; σt = 0 makes the formula's 1/a and Ei(0) non-finite.
// Every non-finite result (σt = 0, overflow of e^{σt(t0 - x_h)}, ...) is returned as 0 and
// counted in non_finite_count(); so are results beyond ±kPaperValueLimit, which are clamped.
class PaperMethod final : public SegmentMethod {
 public:
  // skip_line3 = true drops eq. 29's third line, which vanishes identically for the
  // integrals eq. 22 needs (v^k/(v²+1)^m with k ≤ 2m - 2 is a proper rational function, so it
  // has no polynomial part; the paper observed the zero empirically, §4). As printed
  // (false), the line adds only rounding noise of size ~e^{av}·s!/|a|^{s+1}: a variant for
  // measuring how much of the paper's loss comes from it. The factory uses false.
  explicit PaperMethod(bool skip_line3 = false) : m_skip_line3(skip_line3) {}
  std::string name() const override { return "paper"; }
  void prepare(const RayLightGeometry& geometry, const CosinePolynomial& phase,
               const CosinePolynomial& distribution) override;
  double evaluate(double sigma_t, double t0, double t1) override;
  // Number of evaluate() results that were NaN or ±Inf and were replaced by 0.
  std::uint64_t non_finite_count() const { return m_non_finite; }
  // Results beyond this magnitude are clamped to it (and counted in non_finite_count()).
  static constexpr double kPaperValueLimit = 1e200;

 private:
  RayLightGeometry m_geometry;
  int m_order = 0;            // N - 1 = N_Φ + N_I - 2, the total order
  std::vector<double> m_d;    // d(n, k) at m_d[n·(2·m_order+1) + k], k ≤ 2n (eq. 21)
  std::uint64_t m_non_finite = 0;
  bool m_skip_line3 = false;
};

// Factory entry for make_method("paper").
std::unique_ptr<SegmentMethod> make_paper_method();

}  // namespace haze::methods
