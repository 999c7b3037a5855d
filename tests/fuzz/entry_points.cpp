#include "entry_points.hpp"

#include <stdexcept>
#include <string>

#include "airlight_query.hpp"
#include "haze/fit/distribution_file.hpp"
#include "haze/fit/parse_error.hpp"
#include "haze/fit/profile.hpp"
#include "haze/input/distribution_file.hpp"
#include "haze/input/parse_error.hpp"
#include "haze/renderer/scene.hpp"

namespace haze::fuzz {

void scene(std::string_view bytes) {
  try {
    (void)renderer::parse_scene(bytes, "fuzz.toml", "/nonexistent-haze-fuzz");
  } catch (const renderer::SceneError&) {
  }
}

void ies(std::string_view bytes) {
  try {
    (void)fit::parse_ies(bytes, "fuzz.ies");
  } catch (const fit::ParseError&) {
  }
}

void ldt(std::string_view bytes) {
  try {
    (void)fit::parse_ldt(bytes, "fuzz.ldt");
  } catch (const fit::ParseError&) {
  }
}

void csv_profile(std::string_view bytes) {
  try {
    (void)fit::parse_csv_profile(bytes, "fuzz.csv");
  } catch (const fit::ParseError&) {
  }
}

void distribution_file(std::string_view bytes) {
  try {
    (void)fit::parse_distribution_file(bytes, "fuzz.json");
  } catch (const fit::ParseError&) {
  }
  // As a scene reads it: of one kind, then as a function (invalid_argument for overlapping pieces,
  // reported by the scene at its distribution key).
  for (auto kind : {input::DistributionKind::light, input::DistributionKind::phase}) {
    try {
      (void)input::to_piecewise_cosine(input::parse_distribution_file(bytes, "fuzz.json", kind));
    } catch (const input::ParseError&) {
    } catch (const std::invalid_argument&) {
    }
  }
  // A light file as a spherical-harmonic distribution (spherical and legendre forms), evaluated.
  try {
    const auto d = input::to_spherical_harmonics(input::parse_distribution_file(bytes, "fuzz.json"));
    (void)d(haze::Vec3{0.3, -0.4, 0.5});
  } catch (const input::ParseError&) {
  } catch (const std::invalid_argument&) {
  }
}

void airlight_query(std::string_view bytes) {
  cli::AirlightQueries queries;
  long long line_no = 0;
  while (!bytes.empty()) {
    const std::size_t end = bytes.find('\n');
    const std::string_view line = bytes.substr(0, end);
    bytes = end == std::string_view::npos ? std::string_view{} : bytes.substr(end + 1);
    ++line_no;
    if (line.find_first_not_of(" \t\r") == std::string_view::npos) continue;
    bool failed = false;
    const std::string out = queries.evaluate(line, line_no, failed).dump();
    (void)out;
  }
}

}  // namespace haze::fuzz
