#pragma once
// Image files through OpenImageIO, loaded on first use.
//
// OpenImageIO pulls in about 260 shared libraries (codecs for formats haze never writes), and
// resolving their symbols took ~0.2 s of every haze invocation, for the commands that touch no
// image as much as for render. So the code that calls OpenImageIO lives in a loadable module,
// haze_oiio.so (images/src/oiio_module.cpp), which images() opens with dlopen the first
// time an image is read or written; preload_images() starts that in a background thread so
// that a render overlaps it with its own work. The module is built beside the haze binary;
// the loader looks for it in the executable's directory, then in the build directory it was
// compiled for.
#include <string>
#include <utility>
#include <vector>

namespace haze::images {

using Attributes = std::vector<std::pair<std::string, std::string>>;

// An image to write: pixel-interleaved, row-major from the top; float (EXR) or 8-bit.
struct WriteRequest {
  int width = 0, height = 0;
  int x = 0, y = 0;                    // data window origin in the full frame (EXR)
  int full_width = 0, full_height = 0; // full frame (EXR); 0: the image itself
  std::vector<std::string> channels;   // names (EXR); 8-bit images are R, G, B
  int z_channel = -1;
  const float* floats = nullptr;       // either
  const unsigned char* bytes = nullptr;  // or
  std::string compression;             // EXR compression ("zip"), "" for the default
  int quality = 0;                     // JPEG quality, 0 for the default
  Attributes string_attributes;
  std::vector<std::pair<std::string, int>> int_attributes;
  std::vector<std::pair<std::string, float>> float_attributes;
};

// An image read back: every channel as float (8- and 16-bit values scaled to [0, 1]).
struct ReadResult {
  int width = 0, height = 0, x = 0, y = 0, full_width = 0, full_height = 0;
  std::vector<std::string> channels;
  std::vector<float> pixels;
  bool integer_format = false;  // stored as 8- or 16-bit integers (sRGB previews)
  Attributes attributes;        // every header attribute, as text
};

// The module's entry points; each returns "" on success, else OpenImageIO's message.
struct Module {
  std::string (*write)(const std::string& path, const WriteRequest& image);
  std::string (*read)(const std::string& path, ReadResult& image);
};

// The loaded module (loads it on the first call; thread-safe). Throws std::runtime_error
// naming the places searched when it cannot be loaded.
const Module& images();
// Starts loading the module in a background thread, once; images() then waits for it.
void preload_images();

}  // namespace haze::images

// The module's exported symbol (C linkage, looked up with dlsym).
extern "C" const haze::images::Module* haze_oiio_module();
