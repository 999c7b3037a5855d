// Partial renders: writing a cancelled frame with its tile marks, reading it back, resuming.
#include "haze/renderer/partial.hpp"

#include "haze/images/plugin.hpp"
#include "haze/input/files.hpp"

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <stdexcept>

namespace haze::renderer {

namespace {

constexpr const char* mark_channel = "tile_done";

std::string window_text(const Crop& w) {
  return std::to_string(w.x0) + "," + std::to_string(w.x1) + "," + std::to_string(w.y0) + "," +
         std::to_string(w.y1);
}

int tile_count(const Crop& w) {
  const int t = Frame::tile_size;
  return ((w.width() + t - 1) / t) * ((w.height() + t - 1) / t);
}

// Index of the tile holding pixel (x, y) of the window (window coordinates).
int tile_of(const Crop& w, int x, int y) {
  const int t = Frame::tile_size;
  return (y / t) * ((w.width() + t - 1) / t) + x / t;
}

}  // namespace

bool Frame::complete() const {
  return !tile_done.empty() && std::all_of(tile_done.begin(), tile_done.end(), [](auto d) { return d == 1; });
}

std::filesystem::path partial_path(const std::filesystem::path& output) {
  std::filesystem::path p = output;
  p.replace_extension();
  p += ".partial.exr";
  return p;
}

std::string render_key(const std::filesystem::path& scene_file, const std::string& method,
                       const std::string& shadows, int spp, std::uint64_t seed,
                       std::span<const SceneInput> inputs) {
  std::uint64_t hash = 0;
  try {
    hash = input::hash_file(scene_file);
  } catch (const std::runtime_error&) {
    throw std::runtime_error("cannot read " + scene_file.string());
  }
  std::string key = "scene " + input::hex64(hash) + " method " + method + " shadows " + shadows + " spp " +
                    std::to_string(spp) + " seed " + std::to_string(seed);
  for (const SceneInput& i : inputs) key += " file " + i.name + " " + input::hex64(i.hash);
  return key;
}

namespace {
// The " file NAME HASH" entries of a key, as (NAME, HASH).
std::vector<std::pair<std::string, std::string>> key_files(const std::string& key) {
  std::vector<std::pair<std::string, std::string>> out;
  const std::string tag = " file ";
  std::size_t at = key.find(tag);
  while (at != std::string::npos) {
    const std::size_t next = key.find(tag, at + tag.size());
    const std::string entry = key.substr(at + tag.size(), next == std::string::npos ? std::string::npos
                                                                                    : next - at - tag.size());
    const std::size_t space = entry.rfind(' ');
    if (space != std::string::npos) out.emplace_back(entry.substr(0, space), entry.substr(space + 1));
    at = next;
  }
  return out;
}
}  // namespace

std::string resume_key_file_difference(const std::string& was, const std::string& now) {
  const auto a = key_files(was), b = key_files(now);
  for (const auto& [name, hash] : b) {
    const auto it = std::find_if(a.begin(), a.end(), [&](const auto& e) { return e.first == name; });
    if (it == a.end()) return name + " is read now and was not then";
    if (it->second != hash) return name + " changed since the interrupted render";
  }
  for (const auto& [name, hash] : a)
    if (std::none_of(b.begin(), b.end(), [&](const auto& e) { return e.first == name; }))
      return name + " was read then and is not now";
  return "";
}

void write_partial(const std::filesystem::path& file, const Frame& frame, const RenderMetadata& metadata,
                   const std::string& resume_key) {
  const Crop& w = frame.window;
  const std::size_t nc = frame.channels.size(), np = static_cast<std::size_t>(w.width()) * w.height();
  if (frame.pixels.size() != np * nc || frame.tile_done.size() != static_cast<std::size_t>(tile_count(w)))
    throw std::runtime_error("cannot write " + file.string() + ": the frame has no tile marks");
  // The frame's channels and one more, tile_done.
  Frame out;
  out.full_width = frame.full_width;
  out.full_height = frame.full_height;
  out.window = w;
  out.channels = frame.channels;
  out.channels.emplace_back(mark_channel);
  out.pixels.resize(np * (nc + 1));
  ExtraAttributes extra;
  int finished = 0;
  for (auto d : frame.tile_done) finished += d == 1;
  for (int y = 0; y < w.height(); ++y)
    for (int x = 0; x < w.width(); ++x) {
      const std::size_t p = static_cast<std::size_t>(y) * w.width() + x;
      std::copy_n(&frame.pixels[p * nc], nc, &out.pixels[p * (nc + 1)]);
      out.pixels[p * (nc + 1) + nc] = frame.tile_done[tile_of(w, x, y)] == 1 ? 1.0f : 0.0f;
    }
  extra.emplace_back("haze:partial", std::to_string(finished) + "/" + std::to_string(frame.tile_done.size()));
  extra.emplace_back("haze:tile_size", std::to_string(Frame::tile_size));
  extra.emplace_back("haze:resume_key", resume_key);
  write_image(file, out, metadata, 0, extra);
}

PartialFrame read_partial(const std::filesystem::path& file) {
  const auto fail = [&](const std::string& why) {
    throw std::runtime_error("cannot resume from " + file.string() + ": " + why);
  };
  images::ReadResult in;
  const std::string error = images::images().read(file.string(), in);
  if (!error.empty()) fail(error);
  const auto attribute = [&](const std::string& name) {
    for (const auto& [k, v] : in.attributes)
      if (k == name) return v;
    return std::string();
  };
  const std::string partial = attribute("haze:partial");
  const std::string tile_size = attribute("haze:tile_size");
  if (partial.empty()) fail("not a partial render of haze render (no haze:partial attribute)");
  if (tile_size != std::to_string(Frame::tile_size))
    fail("its tiles are " + tile_size + " pixels, expected " +
         std::to_string(Frame::tile_size));
  const auto mark = std::find(in.channels.begin(), in.channels.end(), mark_channel);
  if (mark == in.channels.end()) fail("it has no tile_done channel");
  const int mark_index = static_cast<int>(mark - in.channels.begin());
  const int nc = static_cast<int>(in.channels.size());

  PartialFrame r;
  r.resume_key = attribute("haze:resume_key");
  Frame& f = r.frame;
  f.full_width = in.full_width;
  f.full_height = in.full_height;
  f.window = Crop{in.x, in.x + in.width, in.y, in.y + in.height};
  for (int c = 0; c < nc; ++c)
    if (c != mark_index) f.channels.push_back(in.channels[c]);
  const std::vector<float>& all = in.pixels;

  const Crop& w = f.window;
  const std::size_t np = static_cast<std::size_t>(w.width()) * w.height();
  f.pixels.resize(np * (nc - 1));
  // A tile is finished when every one of its pixels is marked, unfinished when none is.
  std::vector<int> marked(tile_count(w), 0), size(tile_count(w), 0);
  for (int y = 0; y < w.height(); ++y)
    for (int x = 0; x < w.width(); ++x) {
      const std::size_t p = static_cast<std::size_t>(y) * w.width() + x;
      float* out = &f.pixels[p * (nc - 1)];
      for (int c = 0; c < nc; ++c)
        if (c != mark_index) *out++ = all[p * nc + c];
      const float m = all[p * nc + mark_index];
      if (m != 0.0f && m != 1.0f) fail("tile_done is " + std::to_string(m) + " at pixel (" +
                                       std::to_string(w.x0 + x) + ", " + std::to_string(w.y0 + y) +
                                       "), expected 0 or 1");
      const int t = tile_of(w, x, y);
      marked[t] += m == 1.0f;
      ++size[t];
    }
  f.tile_done.resize(marked.size());
  for (std::size_t t = 0; t < marked.size(); ++t) {
    if (marked[t] != 0 && marked[t] != size[t])
      fail("tile " + std::to_string(t) + " is only partly marked as finished");
    f.tile_done[t] = marked[t] == size[t] ? 1 : 0;
  }
  return r;
}

void adopt_finished_tiles(const Frame& from, Frame& to) {
  const auto fail = [](const std::string& why) {
    throw std::invalid_argument("cannot resume: " + why);
  };
  if (from.full_width != to.full_width || from.full_height != to.full_height)
    fail("the partial render is of a " + std::to_string(from.full_width) + "x" +
         std::to_string(from.full_height) + " frame, this render " + std::to_string(to.full_width) +
         "x" + std::to_string(to.full_height));
  const Crop &a = from.window, &b = to.window;
  if (a.x0 != b.x0 || a.x1 != b.x1 || a.y0 != b.y0 || a.y1 != b.y1)
    fail("the partial render covers the window " + window_text(a) + ", this render " +
         window_text(b) + " (give the same --crop)");
  // EXR files store channels sorted by name: match them by name.
  const std::size_t nc = to.channels.size(), nf = from.channels.size();
  std::vector<std::size_t> source(nc);
  for (std::size_t c = 0; c < nc; ++c) {
    const auto it = std::find(from.channels.begin(), from.channels.end(), to.channels[c]);
    if (it == from.channels.end() || nf != nc)
      fail("the partial render's channels are not this render's (give the same --method)");
    source[c] = static_cast<std::size_t>(it - from.channels.begin());
  }
  if (from.tile_done.size() != to.tile_done.size() || from.pixels.size() != to.pixels.size())
    fail("the partial render's tiles do not match this render's");
  const int t = Frame::tile_size, tiles_x = (b.width() + t - 1) / t;
  for (std::size_t i = 0; i < from.tile_done.size(); ++i) {
    if (from.tile_done[i] != 1) continue;
    const int tx = static_cast<int>(i) % tiles_x, ty = static_cast<int>(i) / tiles_x;
    for (int y = ty * t; y < std::min(b.height(), (ty + 1) * t); ++y)
      for (int x = tx * t; x < std::min(b.width(), (tx + 1) * t); ++x) {
        const std::size_t p = static_cast<std::size_t>(y) * b.width() + x;
        for (std::size_t c = 0; c < nc; ++c) to.pixels[p * nc + c] = from.pixels[p * nf + source[c]];
      }
    to.tile_done[i] = 1;
  }
}

}  // namespace haze::renderer
