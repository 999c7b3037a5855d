#pragma once
// Diagnostics of input files (scenes, distribution files, profiles, queries): every message is
//   file:line:col: error: message
//   <the offending line>
//   <caret under the column>
// with the last two lines only where the text of the line is known, and without ":col" (or
// ":line:col") where the column (or the line) is not.
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace haze::input {

// A 1-based line and column (bytes from the start of the line); 0 means not known.
struct SourcePosition {
  std::uint32_t line = 0, column = 0;
};

// The lines of a text (without their '\n' or "\r\n"), for the line shown under a message.
class SourceLines {
 public:
  SourceLines() = default;
  explicit SourceLines(std::string_view text);
  // Line `line` (1-based), or nullptr when there is no such line.
  const std::string* line(std::uint32_t line) const;

 private:
  std::vector<std::string> m_lines;
};

// One message in the style above. `source_line` (may be null) is the text of line `at.line`;
// the caret keeps its tabs so that it lines up under the column.
std::string format_error(std::string_view file, SourcePosition at, std::string_view message,
                         const std::string* source_line = nullptr);

// Collects errors with their positions; report() lists them sorted by position, each
// formatted by format_error with its line from the text.
class Diagnostics {
 public:
  Diagnostics(std::string_view text, std::string file);

  void error(SourcePosition at, std::string message);
  bool any() const { return !m_errors.empty(); }
  const std::string& file() const { return m_file; }
  std::string report() const;

 private:
  struct Entry {
    SourcePosition at;
    std::string message;
  };
  std::string m_file;
  SourceLines m_lines;
  std::vector<Entry> m_errors;
};

}  // namespace haze::input
