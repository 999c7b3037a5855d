// One lane of the batched kernels' elementary functions, for the scalar path (the lane_*
// functions of expint_detail.hpp): Highway's exp, log, atan, sin and cos (hwy/contrib/math,
// ≤ 1-4 ulp) on a one-lane vector of the best target this CPU supports, so that both paths
// round alike (each operation is lane-wise, so lane i of a wide vector gets the same bits).
// The kernels that use the same routines on whole vectors are compiled from batch.cpp; the
// dispatch picks the same target for both.
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "batch_lanes.cpp"
#include <hwy/foreach_target.h>  // must come before highway.h
#include <hwy/highway.h>
#include <hwy/contrib/math/math-inl.h>

#include "expint_detail.hpp"

HWY_BEFORE_NAMESPACE();
namespace haze::airlight::HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

using D1 = hn::CappedTag<double, 1>;
double LaneExp(double x) { return hn::GetLane(hn::Exp(D1(), hn::Set(D1(), x))); }
double LaneLog(double x) { return hn::GetLane(hn::Log(D1(), hn::Set(D1(), x))); }
double LaneAtan(double x) { return hn::GetLane(hn::Atan(D1(), hn::Set(D1(), x))); }
double LaneSin(double x) { return hn::GetLane(hn::Sin(D1(), hn::Set(D1(), x))); }
double LaneCos(double x) { return hn::GetLane(hn::Cos(D1(), hn::Set(D1(), x))); }
// exp of `count` values in whole vectors (lane-wise, so each value gets LaneExp's bits), the
// last partial vector padded with zeros.
void LaneExpN(const double* HWY_RESTRICT x, double* HWY_RESTRICT out, size_t count) {
  const hn::ScalableTag<double> d;
  const size_t L = hn::Lanes(d);
  size_t i = 0;
  for (; i + L <= count; i += L) hn::StoreU(hn::Exp(d, hn::LoadU(d, x + i)), d, out + i);
  if (i < count) {
    HWY_ALIGN double tail[HWY_MAX_BYTES / sizeof(double)] = {};
    for (size_t j = i; j < count; ++j) tail[j - i] = x[j];
    hn::Store(hn::Exp(d, hn::Load(d, tail)), d, tail);
    for (size_t j = i; j < count; ++j) out[j] = tail[j - i];
  }
}

}  // namespace haze::airlight::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace haze::airlight {

HWY_EXPORT(LaneExp);
HWY_EXPORT(LaneLog);
HWY_EXPORT(LaneAtan);
HWY_EXPORT(LaneSin);
HWY_EXPORT(LaneCos);
HWY_EXPORT(LaneExpN);

namespace detail {
double lane_exp(double x) { return HWY_DYNAMIC_DISPATCH(LaneExp)(x); }
double lane_log(double x) { return HWY_DYNAMIC_DISPATCH(LaneLog)(x); }
double lane_atan(double x) { return HWY_DYNAMIC_DISPATCH(LaneAtan)(x); }
double lane_sin(double x) { return HWY_DYNAMIC_DISPATCH(LaneSin)(x); }
double lane_cos(double x) { return HWY_DYNAMIC_DISPATCH(LaneCos)(x); }
void lane_exp_n(const double* x, double* out, std::size_t count) { HWY_DYNAMIC_DISPATCH(LaneExpN)(x, out, count); }
}  // namespace detail

}  // namespace haze::airlight
#endif
