#include "haze/input/diagnostics.hpp"

#include <algorithm>

namespace haze::input {

SourceLines::SourceLines(std::string_view text) {
  std::size_t start = 0;
  while (start <= text.size()) {
    const std::size_t end = text.find('\n', start);
    std::string_view line = text.substr(start, end == std::string_view::npos ? end : end - start);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    m_lines.emplace_back(line);
    if (end == std::string_view::npos) break;
    start = end + 1;
  }
}

const std::string* SourceLines::line(std::uint32_t line) const {
  return line >= 1 && line <= m_lines.size() ? &m_lines[line - 1] : nullptr;
}

std::string format_error(std::string_view file, SourcePosition at, std::string_view message,
                         const std::string* source_line) {
  std::string out(file);
  if (at.line > 0) {
    // Appended piecewise: GCC 12 warns (-Wrestrict, falsely) about ":" + std::to_string(...).
    out += ':';
    out += std::to_string(at.line);
    if (at.column > 0) {
      out += ':';
      out += std::to_string(at.column);
    }
  }
  out += ": error: ";
  out += message;
  if (source_line && at.line > 0) {
    out += '\n';
    out += *source_line;
    out += '\n';
    // Keep tabs so the caret lines up under the column.
    for (std::size_t i = 0; i + 1 < at.column && i < source_line->size(); ++i)
      out += (*source_line)[i] == '\t' ? '\t' : ' ';
    out += '^';
  }
  return out;
}

Diagnostics::Diagnostics(std::string_view text, std::string file) : m_file(std::move(file)), m_lines(text) {}

void Diagnostics::error(SourcePosition at, std::string message) {
  m_errors.push_back({at, std::move(message)});
}

std::string Diagnostics::report() const {
  auto sorted = m_errors;
  std::stable_sort(sorted.begin(), sorted.end(), [](const Entry& a, const Entry& b) {
    return a.at.line != b.at.line ? a.at.line < b.at.line : a.at.column < b.at.column;
  });
  std::string out;
  for (const Entry& e : sorted) {
    if (!out.empty()) out += '\n';
    out += format_error(m_file, e.at, e.message, m_lines.line(e.at.line));
  }
  return out;
}

}  // namespace haze::input
