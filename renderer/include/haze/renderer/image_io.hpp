#pragma once
// Writing frames as image files (through haze::images, the OpenImageIO module).
#include <cstdint>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "haze/images/image.hpp"
#include "haze/renderer/render.hpp"

namespace haze::renderer {

// What the EXR header records about a render (attributes haze:scene, haze:method, ...).
struct RenderMetadata {
  std::string scene_file;
  std::string method;
  std::string shadows;
  int spp = 1;
  std::uint64_t seed = 0;
  double seconds = 0;
  std::string version;
};

// String attributes (name, value) written to an EXR header besides the metadata.
using ExtraAttributes = std::vector<std::pair<std::string, std::string>>;

// Writes the frame to `file`; the format follows the extension:
//   .exr          32-bit float, every channel of the frame (R, G, B, medium.*, surface.*, Z,
//                 lit_intervals, stderr.* for mc) and the metadata; a crop keeps its place in
//                 the full frame as the EXR data window, so tiles merge with oiiotool;
//   .png .jpg .jpeg  8-bit preview of R, G, B: linear radiance × 2^exposure, clamped, sRGB.
// The image is written to a temporary file in the same directory and renamed over `file`,
// so a failed write never replaces an existing image. Throws std::runtime_error.
// `extra` attributes go into EXR headers as they are (previews have none).
void write_image(const std::filesystem::path& file, const Frame& frame,
                 const RenderMetadata& metadata, double exposure = 0,
                 const ExtraAttributes& extra = {});

// Images read back, and sRGB (haze::images, images/include/haze/images/image.hpp).
using images::Image;
using images::read_image;
using images::srgb_encode;

}  // namespace haze::renderer
