#include "haze/input/parse_error.hpp"

#include <cstdio>

#include "haze/input/diagnostics.hpp"

namespace haze::input {

namespace {
SourcePosition position(int line, int column) {
  return {static_cast<std::uint32_t>(line > 0 ? line : 0), static_cast<std::uint32_t>(line > 0 && column > 0 ? column : 0)};
}
}  // namespace

ParseError::ParseError(std::string file, int line, int column, const std::string& message,
                       std::optional<std::string> source_line)
    : std::runtime_error(format_error(file, position(line, column), message)),
      m_file(std::move(file)),
      m_line(line),
      m_column(column),
      m_message(message),
      m_source_line(std::move(source_line)) {}

std::string ParseError::report() const {
  return format_error(m_file, position(m_line, m_column), m_message, m_source_line ? &*m_source_line : nullptr);
}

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
