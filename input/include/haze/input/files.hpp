#pragma once
// Reading input files with a bound on their size.
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

namespace haze::input {

// The bytes of a regular file of at most `max_bytes`. Throws std::runtime_error with a one-line
// reason (cannot open, not a regular file, larger than the limit).
std::string read_file_limited(const std::filesystem::path& file, std::uintmax_t max_bytes);

// 64-bit FNV-1a of bytes, continuing from `hash` (the offset basis to start).
std::uint64_t fnv1a(std::string_view bytes, std::uint64_t hash = 0xcbf29ce484222325ull);
// fnv1a of a file's bytes, read in pieces (any size). Throws std::runtime_error when it cannot
// be read.
std::uint64_t hash_file(const std::filesystem::path& file);
// The hash as 16 lower-case hex digits.
std::string hex64(std::uint64_t hash);

}  // namespace haze::input
