// A single unoccluded spotlight in fog against mpmath references (reference/fog_light.py).
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "haze/renderer/render.hpp"

namespace {

using namespace haze::renderer;

TEST(Reference, SpotlightInFogMatchesMpmath) {
  std::ifstream in(std::string(HAZE_TEST_DATA_DIR) + "/renderer/reference/fog_light.json");
  ASSERT_TRUE(in);
  const nlohmann::json table = nlohmann::json::parse(in);
  // The scene of fog_light.py.
  const Scene scene = parse_scene(R"(
[medium]
sigma_s = [0.05, 0.1, 0.2]
sigma_a = 0.02
phase = "rayleigh"
[[light]]
position = [0, 4, 0]
axis = [0, -1, 0]
intensity = [10, 20, 30]
distribution = {spot = 4}
)",
                                  "fog.toml", ".");
  for (const char* method : {"closed-form", "raymarch-angle:4000"}) {
    const Integrator integrator(scene, method, "none");
    TraceState state = integrator.make_state();
    double worst = 0;
    for (const auto& row : table["rays"]) {
      const auto& o = row["origin"];
      const auto& d = row["dir"];
      const haze::shadows::Ray ray{
          {o[0].get<double>(), o[1].get<double>(), o[2].get<double>()},
          haze::normalized({d[0].get<double>(), d[1].get<double>(), d[2].get<double>()})};
      const RaySample s = integrator.trace(ray, state);
      for (int c = 0; c < 3; ++c) {
        const double ref = std::stod(row["L"][c].get<std::string>());
        worst = std::max(worst, std::abs(s.medium[c] - ref) / ref);
      }
    }
    // closed-form: double-precision accuracy; raymarch-angle:4000: midpoint-rule error.
    EXPECT_LT(worst, std::string(method) == "closed-form" ? 1e-10 : 1e-5) << method;
  }
}

}  // namespace
