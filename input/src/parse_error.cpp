#include "haze/input/parse_error.hpp"

#include <cstdio>

namespace haze::input {

ParseError::ParseError(std::string file, int line, int column, const std::string& message)
    : std::runtime_error(file + ":" + std::to_string(line) + ":" + std::to_string(column) + ": " +
                         message),
      m_file(std::move(file)),
      m_line(line),
      m_column(column),
      m_message(message) {}

std::string quote_for_message(const std::string& text) {
  std::string out;
  const std::size_t limit = 40;
  for (std::size_t i = 0; i < text.size() && i < limit; ++i) {
    const auto c = static_cast<unsigned char>(text[i]);
    if (c >= 0x20 && c < 0x7f) {
      out += static_cast<char>(c);
    } else {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", c);
      out += buf;
    }
  }
  if (text.size() > limit) out += "...";
  return out;
}

}  // namespace haze::input
