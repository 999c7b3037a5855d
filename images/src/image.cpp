// Images read back through the OpenImageIO module (plugin.hpp), and sRGB.
#include "haze/images/image.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "haze/images/plugin.hpp"

namespace haze::images {

double srgb_encode(double x) {
  x = std::clamp(x, 0.0, 1.0);
  return x <= 0.0031308 ? 12.92 * x : 1.055 * std::pow(x, 1 / 2.4) - 0.055;
}

int Image::channel(const std::string& name) const {
  for (std::size_t i = 0; i < channels.size(); ++i)
    if (channels[i] == name) return static_cast<int>(i);
  return -1;
}

std::string Image::attribute(const std::string& name) const {
  for (const auto& [k, v] : attributes)
    if (k == name) return v;
  return "";
}

Image read_image(const std::filesystem::path& file) {
  ReadResult r;
  const std::string error = images().read(file.string(), r);
  if (!error.empty()) throw std::runtime_error("cannot read " + file.string() + ": " + error);
  Image img;
  img.width = r.width;
  img.height = r.height;
  img.channels = std::move(r.channels);
  img.pixels = std::move(r.pixels);
  img.attributes = std::move(r.attributes);
  // 8-bit previews are sRGB: return linear values like an EXR.
  if (r.integer_format)
    for (float& v : img.pixels)
      v = static_cast<float>(v <= 0.04045 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4));
  return img;
}

}  // namespace haze::images
