// Frames written as image files, through the OpenImageIO module (haze/images/plugin.hpp).
#include "haze/renderer/image_io.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "haze/images/plugin.hpp"

namespace haze::renderer {

namespace {

std::string lower_extension(const std::filesystem::path& file) {
  std::string ext = file.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext;
}

}  // namespace

void write_image(const std::filesystem::path& file, const Frame& frame,
                 const RenderMetadata& meta, double exposure, const ExtraAttributes& extra) {
  const std::string ext = lower_extension(file);
  const bool exr = ext == ".exr";
  if (!exr && ext != ".png" && ext != ".jpg" && ext != ".jpeg")
    throw std::runtime_error("cannot write " + file.string() +
                             ": expected an output file ending in .exr, .png, .jpg or .jpeg");
  const int w = frame.window.width(), h = frame.window.height();
  const std::size_t nc = frame.channels.size();

  images::WriteRequest r;
  r.width = w;
  r.height = h;
  std::vector<unsigned char> bytes;
  if (exr) {
    r.channels = frame.channels;
    for (std::size_t c = 0; c < nc; ++c)
      if (frame.channels[c] == "Z") r.z_channel = static_cast<int>(c);
    r.x = frame.window.x0;
    r.y = frame.window.y0;
    r.full_width = frame.full_width;
    r.full_height = frame.full_height;
    r.compression = "zip";
    r.string_attributes = {{"Software", meta.version},          {"haze:version", meta.version},
                           {"haze:scene", meta.scene_file},     {"haze:method", meta.method},
                           {"haze:shadows", meta.shadows},      {"haze:seed", std::to_string(meta.seed)}};
    r.int_attributes = {{"haze:spp", meta.spp}};
    r.float_attributes = {{"haze:render_time", static_cast<float>(meta.seconds)}};
    for (const auto& kv : extra) r.string_attributes.push_back(kv);
    r.floats = frame.pixels.data();
  } else {
    r.string_attributes = {{"Software", meta.version}};
    if (ext != ".png") r.quality = 95;
    const double scale = std::exp2(exposure);
    bytes.resize(static_cast<std::size_t>(w) * h * 3);
    for (std::size_t p = 0; p < static_cast<std::size_t>(w) * h; ++p)
      for (int c = 0; c < 3; ++c)
        bytes[p * 3 + c] = static_cast<unsigned char>(
            std::lround(255 * srgb_encode(scale * frame.pixels[p * nc + c])));
    r.bytes = bytes.data();
  }

  // Temporary file beside the target, with the same extension so the format is the same.
  const std::filesystem::path dir = file.parent_path().empty() ? "." : file.parent_path();
  std::string tmp_name = file.stem().string();
  tmp_name.insert(tmp_name.begin(), '.');
  tmp_name.append(".haze-tmp-").append(std::to_string(::getpid())).append(ext);
  const std::filesystem::path tmp = dir / tmp_name;
  const std::string error = images::images().write(tmp.string(), r);
  std::error_code ec;
  if (!error.empty()) {
    std::filesystem::remove(tmp, ec);
    throw std::runtime_error("cannot write " + file.string() + ": " + error);
  }
  std::filesystem::rename(tmp, file, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    throw std::runtime_error("cannot write " + file.string() + ": rename failed: " + ec.message());
  }
}

}  // namespace haze::renderer
