#pragma once
// The error a reader of one input file throws at the first problem (profile readers, the
// distribution-file reader): the file, the position and the message.
#include <optional>
#include <stdexcept>
#include <string>

namespace haze::input {

// A malformed input file. what() is the whole message in the style of every input error
// (diagnostics.hpp),
//   "<file>:<line>:<column>: error: expected <what was expected> got '<offending text>'"
// (or "... got end of file"; "<file>: error: ..." for the file as a whole: unreadable, too large,
// a field missing), ready to print. line and column are 1-based, 0 when not known; the column
// counts bytes from the start of the line. The offending text is quoted with bytes outside
// printable ASCII written as \xNN (quote_for_message), so that non-UTF-8 files still give a
// printable message. report() adds the offending line and a caret when the reader gave the line.
class ParseError : public std::runtime_error {
 public:
  // file: the name as the user gave it; line, column ≥ 1 (0: not known); message: the text after
  // "error: "; source_line: the text of line `line`, when known.
  ParseError(std::string file, int line, int column, const std::string& message,
             std::optional<std::string> source_line = std::nullopt);

  // The file name as given to the reader.
  const std::string& file() const { return m_file; }
  // 1-based line of the offending text (0: not known).
  int line() const { return m_line; }
  // 1-based byte column of the offending text (0: not known).
  int column() const { return m_column; }
  // The message alone, without the file and position.
  const std::string& message() const { return m_message; }
  // what(), then the offending line and a caret under the column when the line is known.
  std::string report() const;

 private:
  std::string m_file;
  int m_line;
  int m_column;
  std::string m_message;
  std::optional<std::string> m_source_line;
};

// `text` quoted for an error message: at most 40 bytes (then "..."), bytes outside 0x20..0x7e
// written as \xNN.
std::string quote_for_message(const std::string& text);

}  // namespace haze::input
