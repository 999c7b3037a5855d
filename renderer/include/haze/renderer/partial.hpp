#pragma once
// Partial renders: what an interrupted `haze render` writes (OUT.partial.exr) and what
// `--resume` continues from.
//
// A partial file is the EXR of write_image (same channels, data window and metadata) with one
// more channel, `tile_done`: 1 on every pixel of a finished tile, 0 elsewhere (tiles are the
// Frame::tile_size squares of render(), counted from the window's top-left corner), and the
// string attributes
//   haze:partial     "<finished>/<total>" tiles
//   haze:tile_size   the tile size the marks refer to
//   haze:resume_key  what the pixel values depend on besides the window (render_key below)
// Pixels of unfinished tiles are whatever render() had written there and are rendered anew on
// resume. Finished tiles are stored as 32-bit floats losslessly (zip), so a resumed render is
// bit-identical to an uninterrupted one for every method whose pixels depend only on their
// coordinates, the options and the seed (all of them, mc included).
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>

#include "haze/renderer/image_io.hpp"
#include "haze/renderer/render.hpp"

namespace haze::renderer {

// OUT with its extension replaced by ".partial.exr" (render.png -> render.partial.exr).
std::filesystem::path partial_path(const std::filesystem::path& output);

// The resume key: a 64-bit FNV-1a hash of the scene file's bytes, the method, the shadow
// method, spp and seed, then " file NAME HASH" for each file the scene read (Scene::inputs:
// meshes, distribution files), as one line of text. A resume is refused unless it matches the
// partial file's key. Throws std::runtime_error if the scene file cannot be read.
std::string render_key(const std::filesystem::path& scene_file, const std::string& method,
                       const std::string& shadows, int spp, std::uint64_t seed,
                       std::span<const SceneInput> inputs = {});
// Why two resume keys differ when the difference is in the files the scene read: "NAME changed
// since the interrupted render" (or "... is read now and was not then" / "... was read then and
// is not now"), for the first such file; "" when the files agree (the scene or options differ).
std::string resume_key_file_difference(const std::string& was, const std::string& now);

// Writes `frame` (typically cancelled, Frame::complete() false) as a partial file, through a
// temporary file and a rename like write_image. Throws std::runtime_error.
void write_partial(const std::filesystem::path& file, const Frame& frame, const RenderMetadata& metadata,
                   const std::string& resume_key);

// A partial file read back: the frame with its tile marks, and its resume key.
struct PartialFrame {
  Frame frame;
  std::string resume_key;
};

// Reads a partial file. Throws std::runtime_error naming the file and the problem when it is
// not a readable haze partial file (no haze:partial attribute, no tile_done channel, another
// tile size, or tile marks that do not cover whole tiles).
PartialFrame read_partial(const std::filesystem::path& file);

// Copies the finished tiles (pixels and marks) of `from` into `to`, which render() has set up
// for the same window and channels. Throws std::invalid_argument naming what differs (full
// frame size, window, channels or tile count).
void adopt_finished_tiles(const Frame& from, Frame& to);

}  // namespace haze::renderer
