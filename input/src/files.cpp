#include "haze/input/files.hpp"

#include <fstream>
#include <stdexcept>

namespace haze::input {

std::string read_file_limited(const std::filesystem::path& file, std::uintmax_t max_bytes) {
  std::error_code ec;
  const auto status = std::filesystem::status(file, ec);
  if (ec || !std::filesystem::exists(status)) throw std::runtime_error("cannot open \"" + file.string() + "\"");
  // Checked before reading, so that a device (/dev/zero) or a huge file is not read at all.
  if (!std::filesystem::is_regular_file(status))
    throw std::runtime_error("\"" + file.string() + "\" is not a regular file");
  const std::uintmax_t size = std::filesystem::file_size(file, ec);
  if (ec) throw std::runtime_error("cannot open \"" + file.string() + "\"");
  if (size > max_bytes)
    throw std::runtime_error("\"" + file.string() + "\" is " + std::to_string(size) + " bytes, above the limit of " +
                             std::to_string(max_bytes) + " bytes");
  std::ifstream in(file, std::ios::binary);
  if (!in) throw std::runtime_error("cannot open \"" + file.string() + "\"");
  std::string text(static_cast<std::size_t>(size), '\0');
  in.read(text.data(), static_cast<std::streamsize>(size));
  text.resize(static_cast<std::size_t>(in.gcount()));
  return text;
}

}  // namespace haze::input
