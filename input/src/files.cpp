#include "haze/input/files.hpp"

#include <cstdio>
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

std::uint64_t fnv1a(std::string_view bytes, std::uint64_t hash) {
  for (const char c : bytes) {
    hash ^= static_cast<unsigned char>(c);
    hash *= 0x100000001b3ull;
  }
  return hash;
}

std::uint64_t hash_file(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read \"" + file.string() + "\"");
  std::uint64_t hash = 0xcbf29ce484222325ull;
  std::string buffer(1 << 16, '\0');
  while (in) {
    in.read(buffer.data(), static_cast<std::streamsize>(buffer.size()));
    hash = fnv1a(std::string_view(buffer.data(), static_cast<std::size_t>(in.gcount())), hash);
  }
  if (in.bad()) throw std::runtime_error("cannot read \"" + file.string() + "\"");
  return hash;
}

std::string hex64(std::uint64_t hash) {
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(hash));
  return hex;
}

}  // namespace haze::input
