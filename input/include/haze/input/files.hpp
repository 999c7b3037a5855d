#pragma once
// Reading input files with a bound on their size.
#include <cstdint>
#include <filesystem>
#include <string>

namespace haze::input {

// The bytes of a regular file of at most `max_bytes`. Throws std::runtime_error with a one-line
// reason (cannot open, not a regular file, larger than the limit).
std::string read_file_limited(const std::filesystem::path& file, std::uintmax_t max_bytes);

}  // namespace haze::input
