#pragma once
// Shadow methods: which parts of a view ray a point light illuminates.
//
// For the view ray x(t) = origin + t·dir (|dir| = 1) and a point light, a ShadowMethod
// returns the lit intervals of [0, t_max]: the sorted, disjoint pieces where the segment
// from the light to x(t) is unblocked. t_max may be +∞ (the ray escapes the scene). The
// renderer evaluates the air-light integral on each interval.
//
// Methods, by command-line name:
//   none        the whole of [0, t_max] is lit (no volumetric shadows);
//   sampled:N   visibility tested with shadow rays at N ≥ 2 points spaced evenly in the angle
//               seen from the light (t = x_h + h·tan φ, Table 1 of the seed paper), so a
//               shadow's angular size, not its length along the ray, decides whether it is
//               found; each change of visibility between neighbouring points is refined by
//               bisection in φ until the boundary is known to 1e-7 relative in t. Shadows
//               narrower than the spacing of the points can be missed.
//   exact       shadow volumes (shadow_volumes.hpp): every boundary placed exactly where the
//               ray crosses a silhouette plane of the light, one shadow ray per piece between
//               boundaries; nothing is missed but grazing within single precision.
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "haze/shadows/intervals.hpp"
#include "haze/shadows/ray_scene.hpp"

namespace haze::shadows {

class ShadowMethod {
 public:
  virtual ~ShadowMethod() = default;
  // The command-line name ("none", "sampled:64").
  virtual std::string name() const = 0;
  // Replaces `out` with the lit intervals of [0, t_max] (see above). `out` is reused so that
  // the hot path allocates nothing once it has grown. Thread-safe.
  virtual void lit_intervals(const Ray& ray, Vec3 light, double t_max,
                             std::vector<Interval>& out) const = 0;
  // lit_intervals for up to RayScene::packet_size rays and one light: *outs[i] for rays[i]
  // and t_max[i]. The exact method traces its shadow-volume queries for them as one Embree
  // packet (see ShadowVolumes::lit_intervals_packet); the others go ray by ray.
  virtual void lit_intervals_packet(const Ray* rays, const double* t_max, int n, Vec3 light,
                                    std::vector<Interval>* const* outs) const {
    for (int i = 0; i < n; ++i) lit_intervals(rays[i], light, t_max[i], *outs[i]);
  }
};

// The default method: the most accurate one available.
inline constexpr std::string_view default_shadow_method = "exact";

// Creates a method by name; `scene` must outlive it. "exact" needs the meshes `scene` was
// built from (copied) and builds the volumes of each light in `lights` now (other light
// positions on first use). Throws std::invalid_argument naming the valid forms when `name`
// is not one of them, or when exact shadows get meshes that do not match the scene.
std::unique_ptr<ShadowMethod> make_shadow_method(std::string_view name, const RayScene& scene,
                                                 std::span<const TriangleMesh> meshes = {},
                                                 std::span<const Vec3> lights = {});

}  // namespace haze::shadows
