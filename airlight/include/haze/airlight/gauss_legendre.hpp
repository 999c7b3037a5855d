#pragma once
// Gauss–Legendre rules: the closed form's short-interval rule (moments.cpp, moments_batch-inl.h), the
// fitter's projections and the numerical competitors all take their nodes from here.
#include <vector>

namespace haze::airlight {

// The n-point Gauss–Legendre rule on [-1, 1]: nodes ascending, weights summing to 2.
// n ≥ 1; Newton iteration from Tricomi's initial guess, error ~1 ulp; O(n²) work.
void gauss_legendre_rule(int n, std::vector<double>& nodes, std::vector<double>& weights);

// A rule kept for the process.
struct GaussLegendreRule {
  std::vector<double> nodes, weights;
};

// The n-point rule of gauss_legendre_rule, computed on the first request for that n and kept
// (thread-safe; 1 ≤ n ≤ 256, clamped).
const GaussLegendreRule& gauss_legendre(int n);

}  // namespace haze::airlight
