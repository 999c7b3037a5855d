// haze_oiio.so: the only code that calls OpenImageIO (see haze/images/plugin.hpp for why it is a
// separately loaded module).
#include <OpenImageIO/imageio.h>

#include "haze/images/plugin.hpp"

namespace {

namespace OIIO = OIIO_NAMESPACE;
using haze::images::ReadResult;
using haze::images::WriteRequest;

std::string write_file(const std::string& path, const WriteRequest& r) {
  const bool floats = r.floats != nullptr;
  const int nc = floats ? static_cast<int>(r.channels.size()) : 3;
  OIIO::ImageSpec spec(r.width, r.height, nc, floats ? OIIO::TypeDesc::FLOAT : OIIO::TypeDesc::UINT8);
  if (floats) {
    spec.channelnames = r.channels;
    spec.alpha_channel = -1;
    spec.z_channel = r.z_channel;
    spec.x = r.x;
    spec.y = r.y;
    spec.full_x = 0;
    spec.full_y = 0;
    spec.full_width = r.full_width > 0 ? r.full_width : r.width;
    spec.full_height = r.full_height > 0 ? r.full_height : r.height;
  }
  if (!r.compression.empty()) spec.attribute("compression", r.compression);
  if (r.quality > 0) spec.attribute("CompressionQuality", r.quality);
  for (const auto& [name, value] : r.string_attributes) spec.attribute(name, value);
  for (const auto& [name, value] : r.int_attributes) spec.attribute(name, value);
  for (const auto& [name, value] : r.float_attributes) spec.attribute(name, value);
  auto out = OIIO::ImageOutput::create(path);
  if (!out) {
    const std::string e = OIIO::geterror();
    return e.empty() ? "no image writer for this file name" : e;
  }
  if (!out->open(path, spec)) return out->geterror();
  const bool ok = floats ? out->write_image(OIIO::TypeDesc::FLOAT, r.floats)
                         : out->write_image(OIIO::TypeDesc::UINT8, r.bytes);
  if (!ok) return out->geterror();
  if (!out->close()) return out->geterror();
  return "";
}

std::string read_file(const std::string& path, ReadResult& r) {
  auto in = OIIO::ImageInput::open(path);
  if (!in) {
    const std::string e = OIIO::geterror();
    return e.empty() ? "cannot open the image" : e;
  }
  const OIIO::ImageSpec& spec = in->spec();
  r.width = spec.width;
  r.height = spec.height;
  r.x = spec.x;
  r.y = spec.y;
  r.full_width = spec.full_width;
  r.full_height = spec.full_height;
  r.channels = spec.channelnames;
  r.integer_format = spec.format == OIIO::TypeDesc::UINT8 || spec.format == OIIO::TypeDesc::UINT16;
  r.pixels.resize(static_cast<std::size_t>(spec.width) * spec.height * spec.nchannels);
  if (!in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, r.pixels.data()))
    return in->geterror();
  for (const auto& p : spec.extra_attribs) r.attributes.emplace_back(p.name().string(), p.get_string());
  in->close();
  return "";
}

const haze::images::Module module{write_file, read_file};

}  // namespace

extern "C" __attribute__((visibility("default"))) const haze::images::Module* haze_oiio_module() {
  return &module;
}
