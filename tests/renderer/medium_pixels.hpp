#pragma once
// Pixel-by-pixel comparison of two renders' medium radiance in the mixed error of
// conventions §3, shared by the tests that render with two segment methods.
#include <algorithm>
#include <cmath>
#include <limits>

#include "haze/airlight/geometry.hpp"
#include "haze/airlight/method.hpp"
#include "haze/renderer/render.hpp"

namespace haze::test {

// max over pixels and channels of |a - ref| / (|ref| + 1e-3·B) for the medium channels
// (3..5) of two renders of `scene` at one sample per pixel, with B of conventions §3 over
// each pixel's whole ray, [0, ∞) (an upper bound of the bound of every lit interval on it):
// σs·I·∫ e^{-σt(t+d)}/d² dt · max|Φ| · max|D|, for the scene's one light.
inline double worst_medium_mixed_error(const renderer::Scene& scene, const renderer::Frame& a,
                                       const renderer::Frame& ref) {
  const renderer::PointLight& light = scene.lights.at(0);
  const renderer::Integrator integ(scene, "closed-form", "none");
  const double max_phase = scene.medium.phase.max_abs(), max_d = light.distribution.max_abs();
  const renderer::Rgb sigma_t = scene.medium.sigma_t();
  double worst = 0;
  for (int y = 0; y < scene.camera.height; ++y)
    for (int x = 0; x < scene.camera.width; ++x) {
      const auto ray = integ.camera_ray(x + 0.5, y + 0.5);
      const auto g = airlight::ray_light_geometry(ray.origin, ray.dir, light.position, light.axis);
      for (int c = 0; c < 3; ++c) {
        const double b = scene.medium.sigma_s[c] * light.intensity[c] *
                         airlight::segment_bound(g, sigma_t[c], 0, std::numeric_limits<double>::infinity(),
                                                 max_phase, max_d);
        const double v = a.at(x, y, 3 + c), r = ref.at(x, y, 3 + c);
        worst = std::max(worst, std::abs(v - r) / (std::abs(r) + 1e-3 * b));
      }
    }
  return worst;
}

}  // namespace haze::test
