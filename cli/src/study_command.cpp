// haze study: speed against accuracy of every segment method over the committed mpmath
// stress tables, and where each method fails.
//
//   haze study [--table PATH] [--high-order] [--methods M,...] [--subsample K] [--csv OUT.csv]
//              [--min-ns NS] [--paper-max-order N]
//
// For each method and each value of its parameter (a family name such as "gauss" sweeps its
// default counts; "gauss:24" is one setting), every row of the table is evaluated once for
// its value and then timed: prepare + evaluate repeated until at least --min-ns (default
// 20 µs) have elapsed, the fastest of three such timings, in the same run for every method, on
// one thread. The value is
// L = σs·I·A; the mixed error (conventions §3) is |L - L_ref| / (|L_ref| + 1e-3·B) with the
// table's L_ref and B (references are read, never recomputed). Rows are flagged nan, inf,
// negative (L < -1e-12·B where L_ref ≥ 0) or ok. Rows a method does not model
// (SegmentMethod::unsupported: sun2005 takes isotropic phase and light only) are skipped for it,
// and so are rows above --paper-max-order (default 12) for paper; the summary's "rows" column
// counts the rows each setting ran on.
//
// The table is tests/airlight/reference/segments.jsonl by default (run from the repository
// root); --high-order adds segments_high_order.jsonl from the same folder. The CSV (one line
// per method, parameter and row) is the source of truth for tools/plot_study.py; stdout gets
// a summary per method and parameter: median and worst mixed error, median ns, failures.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "command.hpp"
#include "haze/airlight/cosine_polynomial.hpp"
#include "haze/airlight/method.hpp"
#include "haze/methods/registry.hpp"

namespace {

namespace al = haze::airlight;
using nlohmann::json;

constexpr double inf = std::numeric_limits<double>::infinity();

// One row of a reference table: the query, its reference and the derived study fields.
struct Row {
  std::string id, case_name, mode;
  haze::Vec3 eye, dir, light, axis{0, 0, 1};
  double t0 = 0, t1 = inf;
  double intensity = 1, sigma_s = 0, sigma_a = 0;
  al::CosinePolynomial phase = al::phase::isotropic();
  al::CosinePolynomial distribution = al::distribution::isotropic();
  double ref = 0, bound = 0;
  int phase_order = 0, light_order = 0;
  al::RayLightGeometry geometry;
};

struct TableError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// obj[key] as a vector; TableError naming the key and what it holds unless three numbers.
haze::Vec3 vec(const json& obj, const char* key) {
  const json& j = obj.at(key);
  if (!j.is_array() || j.size() != 3 || !j[0].is_number() || !j[1].is_number() || !j[2].is_number())
    throw TableError(std::string(key) + ": expected [x, y, z] (three numbers), got " + j.dump());
  return {j[0].get<double>(), j[1].get<double>(), j[2].get<double>()};
}

al::CosinePolynomial polynomial(const json& j, bool is_phase) {
  if (j.is_string()) {
    const auto s = j.get<std::string>();
    if (s == "isotropic") return is_phase ? al::phase::isotropic() : al::distribution::isotropic();
    if (s == "rayleigh" && is_phase) return al::phase::rayleigh();
    throw TableError("unknown " + std::string(is_phase ? "phase" : "distribution") + " '" + s + "'");
  }
  if (j.contains("legendre")) {
    const auto c = j["legendre"].get<std::vector<double>>();
    return is_phase ? al::phase::legendre(c) : al::distribution::legendre(c);
  }
  if (j.contains("power")) return al::CosinePolynomial::from_power(j["power"].get<std::vector<double>>());
  throw TableError("expected a name, 'legendre' or 'power': " + j.dump());
}

// Mode for the charts (the paper's Table 4 families, as the stress cases realise them).
std::string mode_of(const json& q, int phase_order, int light_order, bool high_table) {
  if (high_table || phase_order + light_order > 32) return "high_order";
  if (q.value("case", "") == "light_ball") return "light_ball";
  const json& l = q["light"];
  if (l.contains("distribution") && l["distribution"].is_object() && l["distribution"].contains("power")) {
    int nonzero = 0;
    for (const auto& c : l["distribution"]["power"]) nonzero += c.get<double>() != 0;
    if (nonzero == 1 && light_order > 0) return "spot";
  }
  const json& ph = q["medium"].contains("phase") ? q["medium"]["phase"] : json("isotropic");
  if (ph.is_string() && ph.get<std::string>() == "rayleigh") return "rayleigh";
  if (light_order == 0 && phase_order == 0) return "isotropic";
  return "general";
}

std::vector<Row> load_table(const std::string& path, bool high_table) {
  std::ifstream in(path);
  if (!in) throw TableError(path + ": cannot open the reference table (run from the repository root or pass --table)");
  std::vector<Row> out;
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty()) continue;
    try {
      const json q = json::parse(line);
      Row s;
      s.id = q.value("id", std::to_string(out.size()));
      s.case_name = q.value("case", "");
      s.eye = vec(q, "eye");
      s.dir = vec(q, "dir");
      if (q.contains("t0")) s.t0 = q["t0"].get<double>();
      if (q.contains("t1") && !q["t1"].is_string()) s.t1 = q["t1"].get<double>();
      const json& l = q.at("light");
      s.light = vec(l, "position");
      if (l.contains("axis")) s.axis = haze::normalized(vec(l, "axis"));
      s.intensity = l.value("intensity", 1.0);
      if (l.contains("distribution")) s.distribution = polynomial(l["distribution"], false);
      const json& m = q.at("medium");
      s.sigma_s = m.at("sigma_s").get<double>();
      s.sigma_a = m.value("sigma_a", 0.0);
      if (m.contains("phase")) s.phase = polynomial(m["phase"], true);
      s.ref = q.at("L_ref").get<double>();
      s.bound = q.at("B").get<double>();
      s.phase_order = q.value("phase_order", s.phase.order());
      s.light_order = q.value("light_order", s.distribution.order());
      s.mode = mode_of(q, s.phase_order, s.light_order, high_table);
      s.geometry = al::ray_light_geometry(s.eye, s.dir, s.light, s.axis);
      out.push_back(std::move(s));
    } catch (const std::exception& e) {
      throw TableError(path + ":" + std::to_string(line_no) + ": " + e.what());
    }
  }
  return out;
}

// Default sweeps per family.
std::vector<std::string> expand(const std::string& m) {
  auto sweep = [&](std::initializer_list<int> ns) {
    std::vector<std::string> v;
    for (int n : ns) v.push_back(m + ":" + std::to_string(n));
    return v;
  };
  if (m == "gauss") return sweep({4, 8, 16, 32, 64, 128});
  if (m == "raymarch" || m == "raymarch-angle") return sweep({4, 8, 16, 32, 64, 128, 256, 512, 1024});
  if (m == "mc" || m == "mc-equiangular" || m == "mc-distance" || m == "mc-mis")
    return sweep({16, 32, 64, 128, 256, 512, 1024, 2048, 4096});
  if (m == "sun2005") return sweep({32, 64, 128, 256, 512, 1024, 2048});  // table size per axis
  if (m == "taylor") return sweep({2, 4, 6, 8});                          // Taylor terms
  if (m == "graded" || m == "gk" || m == "auto")  // requested tolerances
    return {m + ":1e-3", m + ":1e-6", m + ":1e-9", m + ":1e-12"};
  return {m};
}

struct Result {
  double value = 0, error = 0, ns = 0;
  const char* flag = "ok";
};

double mixed_error(double L, const Row& r) {
  if (L == r.ref) return 0;
  if (!std::isfinite(L)) return inf;
  return std::abs(L - r.ref) / (std::abs(r.ref) + 1e-3 * r.bound);
}

const char* flag_of(double L, const Row& r) {
  if (std::isnan(L)) return "nan";
  if (std::isinf(L)) return "inf";
  if (r.ref >= 0 && L < -1e-12 * r.bound) return "negative";
  return "ok";
}

double checksum = 0;  // keeps the timed work observable

Result measure(al::SegmentMethod& method, const Row& r, double min_ns) {
  using clock = std::chrono::steady_clock;
  const double sigma_t = r.sigma_s + r.sigma_a;
  Result res;
  method.prepare(r.geometry, r.phase, r.distribution);
  res.value = r.sigma_s * r.intensity * method.evaluate(sigma_t, r.t0, r.t1);
  res.error = mixed_error(res.value, r);
  res.flag = flag_of(res.value, r);
  // Timing: prepare + evaluate, repeated (doubling the count) to at least min_ns; then that
  // count twice more, and the fastest of the three is kept (a shared machine's preemptions
  // only ever add time, and one of them in a 20 µs window would multiply a row's cost).
  long reps = 1;
  auto timed = [&](long n) {
    const auto start = clock::now();
    double sum = 0;
    for (long i = 0; i < n; ++i) {
      method.prepare(r.geometry, r.phase, r.distribution);
      sum += method.evaluate(sigma_t, r.t0, r.t1);
    }
    checksum += sum;
    return std::chrono::duration<double, std::nano>(clock::now() - start).count();
  };
  for (;;) {
    const double ns = timed(reps);
    if (ns >= min_ns || reps >= (1L << 30)) {
      res.ns = std::min({ns, timed(reps), timed(reps)}) / reps;
      break;
    }
    reps = ns > 0 ? std::max(reps * 2, static_cast<long>(reps * 1.2 * min_ns / ns)) : reps * 16;
  }
  return res;
}

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const std::size_t i = std::min(v.size() - 1, static_cast<std::size_t>(q * (v.size() - 1) + 0.5));
  return v[i];
}

std::string split_family(const std::string& name, std::string& param) {
  const auto c = name.find(':');
  param = c == std::string::npos ? "0" : name.substr(c + 1);
  // "sun2005" is the 512 × 512 table: one curve with its other sizes.
  if (name == "sun2005") param = "512";
  return c == std::string::npos ? name : name.substr(0, c);
}


struct Options {
  std::string table = "tests/airlight/reference/segments.jsonl";
  bool high_order = false;
  std::vector<std::string> methods{"closed-form",    "paper",          "gauss",       "raymarch",
                                   "raymarch-angle", "mc-equiangular", "mc-distance", "mc-mis",
                                   "sun2005",        "taylor",         "graded",      "gk",
                                   "auto",           "closed-form:1e-3", "closed-form:1e-6",
                                   "closed-form:1e-9", "closed-form:1e-12"};
  int subsample = 1;
  std::string csv;
  double min_ns = 20000;
  // paper costs ~4.6 ms per segment at total order 12 and ~0.17 s at 24 (docs/performance.md):
  // rows above this total order are skipped for it.
  int paper_max_order = 12;
};

int run_study(const Options& o) {
  std::vector<Row> rows;
  try {
    auto add = [&](const std::string& path, bool high) {
      const auto t = load_table(path, high);
      for (std::size_t i = 0; i < t.size(); i += o.subsample) rows.push_back(t[i]);
    };
    add(o.table, false);
    if (o.high_order) {
      const auto slash = o.table.find_last_of('/');
      add((slash == std::string::npos ? std::string() : o.table.substr(0, slash + 1)) +
              "segments_high_order.jsonl",
          true);
    }
  } catch (const TableError& e) {
    std::fprintf(stderr, "haze study: %s\n", e.what());
    return haze::cli::exit_failure;
  }
  std::vector<std::string> names;
  for (const auto& m : o.methods)
    for (const auto& n : expand(m)) names.push_back(n);
  // Validate every name before the long run.
  std::vector<std::unique_ptr<al::SegmentMethod>> methods;
  for (const auto& n : names) {
    try {
      methods.push_back(haze::methods::make_method(n));
    } catch (const std::invalid_argument& e) {
      std::fprintf(stderr, "haze study: --methods: %s\n", e.what());
      return haze::cli::exit_usage;
    }
  }
  std::FILE* csv = nullptr;
  if (!o.csv.empty()) {
    csv = std::fopen(o.csv.c_str(), "w");
    if (!csv) {
      std::fprintf(stderr, "haze study: %s: cannot write the CSV\n", o.csv.c_str());
      return haze::cli::exit_failure;
    }
    std::fprintf(csv, "method,param,id,case,mode,phase_order,light_order,order,H,h_over_len,seg_len,value,"
                      "reference,bound,mixed_error,ns,flag\n");
  }
  std::printf("haze study: %zu segments, %zu method settings, >= %.0f ns per timing, one thread "
              "(timings on a shared machine are noisy: compare within one run)\n",
              rows.size(), names.size(), o.min_ns);
  std::printf("%-16s %6s %11s %11s %11s %10s %7s %5s %5s %6s\n", "method", "param", "median_err",
              "p90_err", "worst_err", "median_ns", ">1e-3", "nan", "neg", "rows");
  for (std::size_t k = 0; k < names.size(); ++k) {
    std::string param;
    const std::string family = split_family(names[k], param);
    std::vector<double> errs, ns;
    int above = 0, nonfinite = 0, negative = 0, skipped = 0;
    for (const Row& r : rows) {
      // Rows outside a method's model (sun2005: isotropic only) or above paper's order cap.
      if (!methods[k]->unsupported(r.phase, r.distribution).empty() ||
          (family == "paper" && r.phase_order + r.light_order > o.paper_max_order)) {
        ++skipped;
        continue;
      }
      const Result res = measure(*methods[k], r, o.min_ns);
      errs.push_back(res.error);
      ns.push_back(res.ns);
      above += !(res.error <= 1e-3);
      nonfinite += std::string_view(res.flag) == "nan" || std::string_view(res.flag) == "inf";
      negative += std::string_view(res.flag) == "negative";
      if (csv) {
        const double sigma_t = r.sigma_s + r.sigma_a;
        const double len = r.t1 - r.t0;
        char len_text[32] = "inf";
        if (!std::isinf(len)) std::snprintf(len_text, sizeof len_text, "%.6e", len);
        std::fprintf(csv, "%s,%s,%s,%s,%s,%d,%d,%d,%.6e,%.6e,%s,%.17g,%.17g,%.17g,%.6e,%.2f,%s\n",
                     family.c_str(), param.c_str(), r.id.c_str(), r.case_name.c_str(), r.mode.c_str(),
                     r.phase_order, r.light_order, r.phase_order + r.light_order,
                     sigma_t * r.geometry.h, std::isinf(len) || len <= 0 ? 0.0 : r.geometry.h / len,
                     len_text, res.value, r.ref, r.bound,
                     res.error, res.ns, res.flag);
      }
    }
    std::printf("%-16s %6s %11.2e %11.2e %11.2e %10.0f %7d %5d %5d %6zu\n", family.c_str(), param.c_str(),
                quantile(errs, 0.5), quantile(errs, 0.9), quantile(errs, 1.0), quantile(ns, 0.5), above,
                nonfinite, negative, rows.size() - skipped);
    std::fflush(stdout);
    if (csv) std::fflush(csv);
  }
  if (csv) std::fclose(csv);
  if (checksum == 1234.5678) std::printf("\n");  // never true; keeps the timed sums live
  return haze::cli::exit_ok;
}

haze::cli::Registration reg{
    "study", "Speed against accuracy of every segment method over the mpmath stress tables",
    [](CLI::App& sub) -> haze::cli::CommandBody {
      auto o = std::make_shared<Options>();
      sub.add_option("--table", o->table, "reference table (JSON lines with L_ref and B)");
      sub.add_flag("--high-order", o->high_order, "also run segments_high_order.jsonl beside --table");
      sub.add_option("--methods", o->methods,
                     "methods: a family (gauss, raymarch, raymarch-angle, mc-equiangular, mc-distance, "
                     "mc-mis, sun2005, taylor, graded, gk, auto) sweeps its default counts or tolerances "
                     "(graded, gk, auto: 1e-3, 1e-6, 1e-9, 1e-12); name:N is one setting (closed-form:1e-6)")
          ->delimiter(',');
      sub.add_option("--subsample", o->subsample, "use every K-th row")->check(CLI::PositiveNumber);
      sub.add_option("--csv", o->csv, "write one line per method, parameter and row");
      sub.add_option("--min-ns", o->min_ns, "minimum time per measurement (ns)")->check(CLI::PositiveNumber);
      sub.add_option("--paper-max-order", o->paper_max_order,
                     "skip rows above this total order for paper (default 12: it costs ms to s per segment there)")
          ->check(CLI::NonNegativeNumber);
      return [o] { return run_study(*o); };
    }};

}  // namespace
