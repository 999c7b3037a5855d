#pragma once
// The segment methods the renderer accepts for --method (besides "mc", the renderer's own
// Monte Carlo reference with shadow rays, which is not a segment method and is handled by
// the integrator).
#include <memory>
#include <string_view>

#include "haze/airlight/method.hpp"

namespace haze::renderer {

// A segment method by command-line name, through methods::make_method (the same code as
// `haze airlight`: closed-form, paper, gauss:N, raymarch:N, raymarch-angle:N, mc-mis:N, ...).
// Throws std::invalid_argument naming the valid forms.
std::unique_ptr<airlight::SegmentMethod> make_segment_method(std::string_view name);

}  // namespace haze::renderer
