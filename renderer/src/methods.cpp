// The method factory of the renderer: airlight's, plus the note about "mc".
#include "haze/renderer/methods.hpp"

#include <stdexcept>
#include <string>

#include "haze/methods/registry.hpp"

namespace haze::renderer {

std::unique_ptr<airlight::SegmentMethod> make_segment_method(std::string_view name) {
  try {
    return methods::make_method(name);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string(e.what()) +
                                "; haze render also accepts mc (Monte Carlo reference)");
  }
}

}  // namespace haze::renderer
