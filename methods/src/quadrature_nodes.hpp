#pragma once
// The quadratures' node transforms (quadrature.cpp), vectorised across the nodes of a panel
// with runtime dispatch (Highway, as airlight/simd.hpp).
#include <cstddef>

namespace haze::methods::detail {

// The panel kinds, in the order of quadrature.cpp's Var.
enum NodeKind : int { kPhi = 0, kRho = 1, kSFinite = 2, kSLaguerre = 3 };

// What a panel's nodes need of the segment.
struct NodeParams {
  int kind = kPhi;
  double mid = 0, half = 0;  // the panel's affine map of [-1, 1] (Laguerre: mid = start, half unused)
  double H = 0, va = 0;      // σt h, v at the segment start
  double weight_scale = 1;   // Laguerre: e^{-start}; otherwise 1
};

// For i < n, from the rule's nodes x[i] and weights w[i]: sin θ, cos θ at node i and the weight
// of Φ(-sin θ) D(·) there, Jacobian and extinction e^{-H (v - v_a)} included (quadrature.cpp's
// header gives the variables). Elementary functions from hwy/contrib/math (≤ 3 ulp).
void panel_nodes(const NodeParams& p, const double* x, const double* w, std::size_t n, double* sin_theta,
                 double* cos_theta, double* weight);

}  // namespace haze::methods::detail
