// haze airlight: the segment integral as a JSON-lines filter (one query per input line, one
// result per output line, in order). Schema in the README ("haze airlight"); each line is
// parsed and evaluated by AirlightQueries (airlight_query.hpp).
#include <iostream>
#include <string>

#include "airlight_query.hpp"
#include "command.hpp"

namespace {

// Reads one line (without its '\n') into `line`, keeping at most max_query_line_bytes and
// discarding the rest of a longer line (`too_long`). False at end of input with nothing read.
bool read_line(std::istream& in, std::string& line, bool& too_long) {
  line.clear();
  too_long = false;
  std::streambuf* buf = in.rdbuf();
  bool any = false;
  for (int c = buf->sbumpc(); c != std::char_traits<char>::eof(); c = buf->sbumpc()) {
    any = true;
    if (c == '\n') return true;
    if (line.size() < haze::cli::max_query_line_bytes) line.push_back(static_cast<char>(c));
    else too_long = true;
  }
  return any;
}

int run_airlight() {
  haze::cli::AirlightQueries queries;
  std::string line;
  bool too_long = false;
  long long line_no = 0;
  int failures = 0;
  while (read_line(std::cin, line, too_long)) {
    ++line_no;
    if (!too_long && line.find_first_not_of(" \t\r") == std::string::npos) continue;  // blank lines
    bool failed = false;
    nlohmann::ordered_json out;
    if (too_long) {
      out["error"] = haze::cli::query_error(line_no, "expected a line of at most " +
                                                         std::to_string(haze::cli::max_query_line_bytes) +
                                                         " bytes (16 MiB), got more");
      failed = true;
    } else {
      out = queries.evaluate(line, line_no, failed);
    }
    if (failed) ++failures;
    std::cout << out.dump() << '\n';
  }
  std::cout.flush();
  return failures == 0 ? haze::cli::exit_ok : haze::cli::exit_failure;
}

haze::cli::Registration reg{
    "airlight",
    "Evaluate air-light segment integrals: JSON queries on stdin, one per line; one JSON result per line",
    [](CLI::App& sub) -> haze::cli::CommandBody {
      sub.footer(
          "Each input line is a query such as\n"
          "  {\"eye\":[0,0,0], \"dir\":[1,0,0], \"t0\":0, \"t1\":10,\n"
          "   \"light\":{\"position\":[5,1,0], \"axis\":[0,-1,0], \"intensity\":1, \"distribution\":{\"spot\":10}},\n"
          "   \"medium\":{\"sigma_s\":0.1, \"sigma_a\":0.02, \"phase\":\"rayleigh\"}, \"method\":\"closed-form\"}\n"
          "Output per line: {\"L\": radiance, \"terms\": total order, \"bound\": B, \"method\": name}\n"
          "or {\"error\": \"<stdin>:N: error: ...\"}; the exit status is 1 if any line failed.\n"
          "Defaults: t0 0, t1 \"inf\", axis [0,0,1], intensity 1, distribution isotropic,\n"
          "sigma_a 0, phase isotropic, method closed-form. See the README for the full schema.");
      return [] { return run_airlight(); };
    }};

}  // namespace
