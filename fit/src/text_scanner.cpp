#include "text_scanner.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>

namespace haze::fit {

namespace detail {

TextScanner::TextScanner(std::string_view text, std::string file)
    : m_text(text), m_file(std::move(file)) {
  m_line_starts.push_back(0);
  for (std::size_t i = 0; i < text.size(); ++i)
    if (text[i] == '\n' && i + 1 < text.size()) m_line_starts.push_back(i + 1);
}

std::pair<int, int> TextScanner::line_col(std::size_t offset) const {
  // End of a file whose last line ends in '\n': the start of the (empty) line after it.
  if (offset >= m_text.size() && !m_text.empty() && m_text.back() == '\n')
    return {static_cast<int>(m_line_starts.size()) + 1, 1};
  // The last line start at or before offset.
  const auto it = std::upper_bound(m_line_starts.begin(), m_line_starts.end(), offset);
  const std::size_t line = static_cast<std::size_t>(it - m_line_starts.begin()) - 1;
  return {static_cast<int>(line) + 1, static_cast<int>(offset - m_line_starts[line]) + 1};
}

void TextScanner::fail_at(std::size_t offset, const std::string& message) const {
  const auto [line, col] = line_col(std::min(offset, m_text.size()));
  // The offending line for ParseError::report()'s caret (none past the last line).
  std::optional<std::string> text;
  if (static_cast<std::size_t>(line) <= m_line_starts.size()) {
    const std::size_t start = m_line_starts[static_cast<std::size_t>(line) - 1];
    std::size_t end = m_text.find('\n', start);
    if (end == std::string_view::npos) end = m_text.size();
    if (end > start && m_text[end - 1] == '\r') --end;
    text = std::string(m_text.substr(start, end - start));
  }
  throw ParseError(m_file, line, col, message, std::move(text));
}

void TextScanner::fail(const Token& got, const std::string& expected) const {
  if (got.at_end()) fail_at(got.offset, "expected " + expected + " got end of file");
  fail_at(got.offset, "expected " + expected + " got '" + quote_for_message(std::string(got.text)) + "'");
}

namespace {
bool is_blank(char c, bool comma) {
  return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\f' || c == '\v' || c == '\x1a' ||
         (comma && c == ',');
}
}  // namespace

Token TextScanner::next_token(bool comma_separates) {
  while (m_pos < m_text.size() && is_blank(m_text[m_pos], comma_separates)) ++m_pos;
  const std::size_t start = m_pos;
  while (m_pos < m_text.size() && !is_blank(m_text[m_pos], comma_separates)) ++m_pos;
  return Token{m_text.substr(start, m_pos - start), start};
}

std::string_view TextScanner::line(std::size_t i) const {
  const std::size_t b = m_line_starts[i];
  std::size_t e = i + 1 < m_line_starts.size() ? m_line_starts[i + 1] : m_text.size();
  if (e > b && m_text[e - 1] == '\n') --e;
  if (e > b && m_text[e - 1] == '\r') --e;
  return m_text.substr(b, e - b);
}

CsvTable read_two_column_table(const TextScanner& s, const std::string& two_fields) {
  CsvTable table;
  bool seen = false;
  for (std::size_t i = 0; i < s.line_count(); ++i) {
    std::string_view l = s.line(i);
    const std::size_t hash = l.find('#');
    if (hash != std::string_view::npos) l = l.substr(0, hash);
    if (trim(l).empty()) continue;
    const std::size_t base = s.line_offset(i);
    std::vector<Token> f;
    if (l.find_first_of(",;") != std::string_view::npos) {
      for (std::size_t k = 0; k <= l.size();) {
        std::size_t e = l.find_first_of(",;", k);
        if (e == std::string_view::npos) e = l.size();
        const std::string_view raw = l.substr(k, e - k);
        const std::string_view t = trim(raw);
        f.push_back(Token{t, base + k + static_cast<std::size_t>(t.data() - raw.data())});
        k = e + 1;
      }
      if (f.size() > 1 && f.back().text.empty()) f.pop_back();  // a trailing separator
    } else {
      TextScanner ls(l, s.file());
      for (Token t = ls.next_token(false); !t.at_end(); t = ls.next_token(false))
        f.push_back(Token{t.text, base + t.offset});
    }
    // A line of only token separators that trim() keeps (form feed, vertical tab, DOS end of
    // file 0x1a) is blank too (found by fuzzing: f[0] of an empty row was read).
    if (f.empty()) continue;
    if (!seen && !to_number(f[0].text)) {  // one header line before the data
      seen = true;
      table.header = f;
      continue;
    }
    seen = true;
    if (f.size() > 2) s.fail(f[2], two_fields);
    if (f.size() < 2) s.fail_at(base + l.size(), "expected " + two_fields + " got " + std::to_string(f.size()));
    table.rows.push_back({f[0], f[1]});
  }
  return table;
}

std::optional<double> to_number(std::string_view token, bool decimal_comma) {
  std::string buf(token);
  if (decimal_comma) std::replace(buf.begin(), buf.end(), ',', '.');
  std::size_t start = 0;
  if (!buf.empty() && buf[0] == '+') start = 1;
  if (start >= buf.size()) return std::nullopt;
  // from_chars accepts "inf"/"nan": refuse them explicitly (only finite numbers are data).
  double v = 0;
  const char* first = buf.data() + start;
  const char* last = buf.data() + buf.size();
  const auto [ptr, ec] = std::from_chars(first, last, v);
  if (ec != std::errc() || ptr != last || !std::isfinite(v)) return std::nullopt;
  return v;
}

std::optional<long> to_integer(std::string_view token, bool decimal_comma) {
  const auto v = to_number(token, decimal_comma);
  if (!v || *v != std::floor(*v) || std::fabs(*v) > 1e15) return std::nullopt;
  return static_cast<long>(*v);
}

double expect_number(TextScanner& s, const std::string& what, bool comma_separates, bool decimal_comma) {
  const Token t = s.next_token(comma_separates);
  const auto v = to_number(t.text, decimal_comma);
  if (!v) s.fail(t, what);
  return *v;
}

long expect_integer(TextScanner& s, const std::string& what, bool comma_separates, bool decimal_comma) {
  const Token t = s.next_token(comma_separates);
  const auto v = to_integer(t.text, decimal_comma);
  if (!v) s.fail(t, what);
  return *v;
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t' || s.front() == '\r')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

std::string lower(std::string_view s) {
  std::string out(s);
  for (char& c : out)
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
  return out;
}

}  // namespace detail
}  // namespace haze::fit
