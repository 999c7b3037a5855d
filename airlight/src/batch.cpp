// Batched closed-form segments and S_1 = e^z E_1(z), vectorised with Highway (see batch.hpp):
// the driver. Every kernel is the lane-wise transcription of a scalar routine, so the
// derivations, regions and error analyses are those of the scalar files, and the per-target
// code sits in -inl.h headers beside the file it mirrors:
//
//  batch_complex-inl.h  vector types, complex arithmetic written out (expint_detail.hpp's
//                       cmul, norm2, recip_plain, mul_add_rounded, lane_atan2_first_quadrant)
//  expint_batch-inl.h   S_1 over its three regions (expint.cpp)
//  moments_batch-inl.h  segment ends, route choice and one function per route (moments.cpp)
//  batch.cpp            this file: SegmentChunk (one vector of segments, as closed_form.cpp's
//                       evaluate), ClosedFormBatch and E1ScaledBatch (rays and lanes cut into
//                       vectors), the dynamic dispatch
//  batch_lanes.cpp      the kernels' elementary functions on one lane, for the scalar path
//
// This is the one file Highway's foreach_target compiles once per target; it includes the
// three headers, so each target's kernels are one translation unit (inlined as before).
//
// Elementary functions: exp, log and atan from hwy/contrib/math (≤ 1-4 ulp), sin/cos in the
// series region from it too and, on the short interval (δ/2 ≤ 0.1), from Taylor polynomials;
// atan2 for the first quadrant as atan of the smaller over the larger. No differences from the
// scalar path: it uses these elementary functions (one lane of the same Highway routines,
// batch_lanes.cpp), writes complex products, |w|² and 1/w out as here, takes sqrt(u² + 1)
// where this takes it, and on Olver's route runs the same adjoint (y during the elimination, z
// back from K, the blocked sums of moments.cpp block_sums). The library is compiled with
// -ffp-contract=off, so the only fused multiply-adds are the explicit ones (inside Highway's
// functions and the block Horner), the same in both paths. The two give the same bits on every
// lane (tests/airlight/test_batch.cpp). Lanes on the rare routes (σt = 0, |z| outside
// [1e-100, 1e100], trig_moments' far tail, an Olver solve longer than kBatchOlverMaxSteps)
// are flagged and left to the scalar path. Batches of ≤ 4 lanes run on the AVX2 kernels when
// the CPU has them (closed_form_batch).
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "batch.cpp"
#include <hwy/foreach_target.h>  // must come before highway.h
#include <hwy/highway.h>
#include <hwy/contrib/math/math-inl.h>

#include "haze/airlight/batch.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdint>
#include <limits>

#include "expint_detail.hpp"
#include "haze/airlight/expint.hpp"

#include "batch_complex-inl.h"
#include "expint_batch-inl.h"
#include "moments_batch-inl.h"

HWY_BEFORE_NAMESPACE();
namespace haze::airlight::HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

void E1ScaledBatch(const double* HWY_RESTRICT re, const double* HWY_RESTRICT im,
                   double* HWY_RESTRICT out_re, double* HWY_RESTRICT out_im, std::size_t count) {
  const D d;
  const std::size_t lanes = hn::Lanes(d);
  HWY_ALIGN double br[kMaxLanes], bi[kMaxLanes], orr[kMaxLanes], oi[kMaxLanes];
  for (std::size_t i = 0; i < count; i += lanes) {
    const std::size_t n = std::min(lanes, count - i);
    for (std::size_t j = 0; j < lanes; ++j) {
      br[j] = re[i + std::min(j, n - 1)];
      bi[j] = im[i + std::min(j, n - 1)];
    }
    const C z{hn::Load(d, br), hn::Load(d, bi)};
    const V r = hn::Sqrt(CNorm(z));
    const M ok = hn::And(hn::Ge(r, hn::Set(d, kTinyZ)), hn::Le(r, hn::Set(d, kHugeZ)));
    C s;
    E1Scaled<1>(d, &z, &ok, &s);
    hn::Store(s.re, d, orr);
    hn::Store(s.im, d, oi);
    for (std::size_t j = 0; j < n; ++j) {
      if (!(std::hypot(br[j], bi[j]) >= kTinyZ && std::hypot(br[j], bi[j]) <= kHugeZ) ||
          !(orr[j] == orr[j])) {
        const std::complex<double> v = expint_e1_scaled({br[j], bi[j]});
        orr[j] = v.real();
        oi[j] = v.imag();
      }
      out_re[i + j] = orr[j];
      out_im[i + j] = oi[j];
    }
  }
}

// In per-lane mode (BatchRay::lane_h set) `ray`'s lane_* arrays are those of this one vector
// (ClosedFormBatch copies them into aligned buffers; γ k-major with stride Lanes(d)).
struct Work {
  const BatchRay* ray;
  BatchScratch* scratch;
};

// One vector of lanes (closed_form.cpp ClosedFormMethod::evaluate on each): the segments'
// ends, the routes, Σ γ_k M_k on each, and e^{log prefactor} times the sum; out and scalar are
// arrays of Lanes(d) entries.
void SegmentChunk(const Work& w, const double* sig_p, const double* t0_p, const double* t1_p,
                  double* out, unsigned char* scalar) {
  const D d;
  const std::size_t lanes = hn::Lanes(d);
  const int n = w.ray->order;
  const V zero = hn::Zero(d), one = hn::Set(d, 1.0);
  const V inf = hn::Set(d, std::numeric_limits<double>::infinity());
  const RayLanes r(d, *w.ray);
  const Ends s = SegmentEnds(d, r, hn::Load(d, sig_p), hn::Load(d, t0_p), hn::Load(d, t1_p));
  const Routes routes = ChooseRoutes(d, n, s);
  M to_scalar = routes.to_scalar;
  V sum = zero;
  V sum_short = zero;
  if (!hn::AllFalse(d, routes.short_lanes))
    sum_short = ShortIntervalSum(d, r, n, s, routes.short_lanes, w.scratch->moments);
  if (!hn::AllFalse(d, routes.work)) sum = RecurrenceSum(d, r, n, s, routes, to_scalar, *w.scratch);
  sum = hn::IfThenElse(routes.short_lanes, sum_short, sum);
  // e^{log prefactor} · sum, combined in the exponent; 0 for a zero or non-finite sum.
  const M nonzero = hn::And(hn::Ne(sum, zero), hn::Lt(hn::Abs(sum), inf));
  const V log_abs = hn::Log(d, hn::IfThenElse(nonzero, hn::Abs(sum), one));
  const V expo = hn::IfThenElse(nonzero, hn::Add(s.log_prefactor, log_abs), zero);
  to_scalar = hn::Or(to_scalar, hn::And(nonzero, hn::Gt(expo, hn::Set(d, 700.0))));
  const V value = hn::IfThenElseZero(nonzero, hn::CopySign(hn::Exp(d, hn::Min(expo, hn::Set(d, 700.0))), sum));
  hn::Store(value, d, out);
  HWY_ALIGN double flag[kMaxLanes];
  hn::Store(hn::IfThenElseZero(to_scalar, one), d, flag);
  for (std::size_t i = 0; i < lanes; ++i) scalar[i] = flag[i] != 0;
}

void ClosedFormBatch(const BatchRay& ray, const double* HWY_RESTRICT sigma_t, const double* HWY_RESTRICT t0,
                     const double* HWY_RESTRICT t1, std::size_t count, double* HWY_RESTRICT out,
                     unsigned char* HWY_RESTRICT scalar, BatchScratch& scratch) {
  const D d;
  const std::size_t lanes = hn::Lanes(d);
  BatchRay chunk = ray;  // per-lane mode: lane_* point at this vector's aligned copies
  const Work w{&chunk, &scratch};
  HWY_ALIGN double bs[kMaxLanes], b0[kMaxLanes], b1[kMaxLanes], bo[kMaxLanes];
  HWY_ALIGN double bh[kMaxLanes], bxh[kMaxLanes], bxl[kMaxLanes], blh[kMaxLanes];
  unsigned char bf[kMaxLanes];
  const bool per_lane = ray.lane_h != nullptr;
  const std::size_t terms = static_cast<std::size_t>(ray.order) + 1;
  double* gre = nullptr;
  double* gim = nullptr;
  if (per_lane) {
    // γ of one vector, k-major: re[k·lanes + j], then im; 64-byte aligned via the offset.
    if (scratch.gamma.size() < 2 * terms * lanes + 8) scratch.gamma.resize(2 * terms * lanes + 8);
    double* base = scratch.gamma.data();
    while (reinterpret_cast<std::uintptr_t>(base) % (lanes * sizeof(double)) != 0 &&
           base < scratch.gamma.data() + 8)
      ++base;
    gre = base;
    gim = base + terms * lanes;
    chunk.lane_h = bh;
    chunk.lane_x_h = bxh;
    chunk.lane_x_h_lo = bxl;
    chunk.lane_log_h = blh;
    chunk.lane_gamma_re = gre;
    chunk.lane_gamma_im = gim;
  }
  for (std::size_t i = 0; i < count; i += lanes) {
    // Each vector through aligned buffers; a short last vector repeats its last lane.
    const std::size_t n = std::min(lanes, count - i);
    for (std::size_t j = 0; j < lanes; ++j) {
      const std::size_t src = i + std::min(j, n - 1);
      bs[j] = sigma_t[src];
      b0[j] = t0[src];
      b1[j] = t1[src];
      if (per_lane) {
        bh[j] = ray.lane_h[src];
        bxh[j] = ray.lane_x_h[src];
        bxl[j] = ray.lane_x_h_lo[src];
        blh[j] = ray.lane_log_h[src];
        for (std::size_t k = 0; k < terms; ++k) {
          gre[k * lanes + j] = ray.lane_gamma_re[k * count + src];
          gim[k * lanes + j] = ray.lane_gamma_im[k * count + src];
        }
      }
    }
    SegmentChunk(w, bs, b0, b1, bo, bf);
    for (std::size_t j = 0; j < n; ++j) {
      out[i + j] = bo[j];
      scalar[i + j] = bf[j];
    }
  }
}

std::size_t BatchLanes() { return hn::Lanes(D()); }

}  // namespace haze::airlight::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace haze::airlight {

HWY_EXPORT(ClosedFormBatch);
HWY_EXPORT(E1ScaledBatch);
HWY_EXPORT(BatchLanes);

void closed_form_batch(const BatchRay& ray, const double* sigma_t, const double* t0, const double* t1,
                       std::size_t count, double* out, unsigned char* scalar, BatchScratch& scratch) {
#if (HWY_TARGETS & HWY_AVX2) && !(HWY_STATIC_TARGET & HWY_AVX2)
  // Up to 4 lanes (one interval in 3 colour channels): the 4-wide AVX2 kernels, when the CPU
  // has them, rather than a 512-bit vector with half its lanes idle. On CPUs that execute
  // 512-bit operations as two 256-bit halves (AMD Zen 4, this machine) this is measured 1.25x
  // faster at 3 lanes; elsewhere it costs the same.
  static const bool has_avx2 = (hwy::SupportedTargets() & HWY_AVX2) != 0;
  if (count <= 4 && has_avx2) {
    N_AVX2::ClosedFormBatch(ray, sigma_t, t0, t1, count, out, scalar, scratch);
    return;
  }
#endif
  HWY_DYNAMIC_DISPATCH(ClosedFormBatch)(ray, sigma_t, t0, t1, count, out, scalar, scratch);
}

void expint_e1_scaled_batch(const double* re, const double* im, double* out_re, double* out_im,
                            std::size_t count) {
  HWY_DYNAMIC_DISPATCH(E1ScaledBatch)(re, im, out_re, out_im, count);
}

std::size_t batch_lanes() { return HWY_DYNAMIC_DISPATCH(BatchLanes)(); }

}  // namespace haze::airlight
#endif
