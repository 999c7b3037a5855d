#pragma once
// Images read back as float channels (any format OpenImageIO reads, through the module of
// plugin.hpp), and the sRGB transfer function.
#include <cstddef>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace haze::images {

// An image read back: its channel names and pixel-interleaved float values.
struct Image {
  int width = 0, height = 0;
  std::vector<std::string> channels;
  std::vector<float> pixels;
  float at(int x, int y, int c) const {
    return pixels[(static_cast<std::size_t>(y) * width + x) * channels.size() + c];
  }
  // Index of a channel by name, -1 if absent.
  int channel(const std::string& name) const;
  // The value of a string attribute read from the file's header ("" if absent).
  std::vector<std::pair<std::string, std::string>> attributes;
  std::string attribute(const std::string& name) const;
};

// Reads any image OpenImageIO reads. Throws std::runtime_error.
Image read_image(const std::filesystem::path& file);

// The sRGB transfer function of a linear value in [0, 1].
double srgb_encode(double linear);

}  // namespace haze::images
