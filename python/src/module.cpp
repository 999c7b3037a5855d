// The Python module `haze` (pybind11): segment integrals, phase functions and distributions,
// scenes and renders, with NumPy arrays in and out (docs/python.md). It binds the code the
// command line runs: segments() evaluates each ray as a `haze airlight` query line does
// (cli/src/airlight_query.hpp), render() calls renderer::render as `haze render` does.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <future>
#include <limits>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "airlight_query.hpp"
#ifdef HAZE_PYTHON_FIT
#include "haze/fit/distribution_file.hpp"
#include "haze/fit/fit.hpp"
#include "haze/fit/profile.hpp"
#include "haze/fit/symmetric.hpp"
#include "haze/input/distribution_file.hpp"
#include "haze/input/parse_error.hpp"
#endif
#include "haze/images/image.hpp"
#include "haze/input/files.hpp"
#include "haze/input/grammar.hpp"
#include "haze/input/limits.hpp"
#include "haze/input/reader.hpp"
#include "haze/input/value.hpp"
#include "haze/renderer/render.hpp"
#include "haze/renderer/scene.hpp"

namespace py = pybind11;
using nlohmann::json;

namespace {

// haze.Error (a ValueError): bad input, with the text the command line prints.
struct Error : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// A Python object of the query grammar (dict, list, str, numbers) as JSON, through Python's
// own json module (so that what haze airlight reads on a line is exactly what is parsed here).
json to_json(const py::handle& obj, const char* what) {
  std::string text;
  try {
    text = py::module_::import("json").attr("dumps")(obj, py::arg("allow_nan") = false).cast<std::string>();
  } catch (py::error_already_set&) {
    throw Error(std::string(what) + ": expected JSON-like values (dict, list, str, numbers), got " +
                std::string(py::str(py::repr(obj))));
  }
  return json::parse(text);
}

using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

// A phase function or light distribution read from the shared grammar (haze/input/grammar.hpp).
struct Function {
  haze::input::Function f;
};
struct PhaseFunction : Function {};
struct DistributionFunction : Function {};

haze::input::Function read_function(const py::handle& obj, bool phase) {
  const json v = to_json(obj, phase ? "Phase" : "Distribution");
  haze::input::Reader reader(haze::input::Syntax::json, [&](haze::input::SourcePosition, std::string m) {
    throw Error(m);
  });
  const haze::input::FileLoader files = [](const std::string& name, std::string& shown) {
    shown = name;
    return haze::input::read_file_limited(name, haze::input::max_file_bytes);
  };
  std::optional<haze::input::Function> r;
  try {
    r = phase ? haze::input::read_phase(reader, haze::input::Value(v), "phase", files)
              : haze::input::read_distribution(reader, haze::input::Value(v), "distribution", files);
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    throw Error(e.what());
  }
  if (!r) throw Error(phase ? "phase: invalid" : "distribution: invalid");
  return *r;
}

py::array_t<double> evaluate_function(const Function& f, const Array& x) {
  py::array_t<double> out(std::vector<py::ssize_t>(x.shape(), x.shape() + x.ndim()));
  const double* in = x.data();
  double* o = out.mutable_data();
  const py::ssize_t n = x.size();
  {
    py::gil_scoped_release release;
    for (py::ssize_t i = 0; i < n; ++i) {
      const double c = in[i];
      // Outside [-1, 1] a cosine is meaningless: NaN in, NaN out would break the no-NaN rule.
      o[i] = (c >= -1 && c <= 1) ? f.f.f(c) : 0.0;
    }
  }
  for (py::ssize_t i = 0; i < n; ++i)
    if (!(in[i] >= -1 && in[i] <= 1))
      throw Error("expected cosines in [-1, 1], got " + haze::input::Reader::format(in[i]) + " at index " +
                  std::to_string(i));
  return out;
}

// Rows of a (n, 3) or (3,) array (broadcast), or of a (n,) or scalar array.
struct Rows {
  const double* data;
  py::ssize_t n;       // rows (1: broadcast)
  py::ssize_t stride;  // doubles between rows (0 when broadcast)
};

Rows vec_rows(const Array& a, const char* what) {
  if (a.ndim() == 1 && a.shape(0) == 3) return {a.data(), 1, 0};
  if (a.ndim() == 2 && a.shape(1) == 3) return {a.data(), a.shape(0), 3};
  throw Error(std::string(what) + ": expected an array of shape (n, 3) or (3,)");
}

Rows scalar_rows(const Array& a, const char* what) {
  if (a.ndim() == 0 || (a.ndim() == 1 && a.shape(0) == 1)) return {a.data(), 1, 0};
  if (a.ndim() == 1) return {a.data(), a.shape(0), 1};
  throw Error(std::string(what) + ": expected an array of shape (n,) or a number");
}

struct SegmentBatch {
  haze::cli::SegmentSetup setup;
  std::unique_ptr<haze::airlight::PiecewiseMethod> method;
  Rows eye, dir, t0, t1;
  py::ssize_t n = 1;
};

SegmentBatch prepare_batch(const Array& eye, const Array& dir, const Array& t0, const Array& t1,
                           const py::object& light, const py::object& medium, const std::string& method,
                           const py::object& tol) {
  SegmentBatch b;
  b.eye = vec_rows(eye, "eye");
  b.dir = vec_rows(dir, "dir");
  b.t0 = scalar_rows(t0, "t0");
  b.t1 = scalar_rows(t1, "t1");
  for (const Rows* r : {&b.eye, &b.dir, &b.t0, &b.t1})
    if (r->n != 1) {
      if (b.n != 1 && b.n != r->n)
        throw Error("eye, dir, t0 and t1: expected the same number of rows (or one, broadcast), got " +
                    std::to_string(b.n) + " and " + std::to_string(r->n));
      b.n = r->n;
    }
  for (const Rows* r : {&b.eye, &b.dir, &b.t0, &b.t1})
    if (r->n == 0) b.n = 0;
  const json jl = to_json(light, "light"), jm = to_json(medium, "medium"), jmethod = method;
  json jtol;
  if (!tol.is_none()) jtol = to_json(tol, "tol");
  try {
    b.setup = haze::cli::parse_segment_setup(jl, jm, &jmethod, tol.is_none() ? nullptr : &jtol);
    b.method = haze::cli::make_segment_method(b.setup.method);
  } catch (const std::exception& e) {
    throw Error(e.what());
  }
  return b;
}

// Evaluates every row (GIL released); returns the first bad row's message, "" if none.
std::string run_batch(SegmentBatch& b, double* L, double* B) {
  py::gil_scoped_release release;
  for (py::ssize_t i = 0; i < b.n; ++i) {
    const double* e = b.eye.data + i * b.eye.stride;
    const double* d = b.dir.data + i * b.dir.stride;
    const double t0 = b.t0.data[i * b.t0.stride], t1 = b.t1.data[i * b.t1.stride];
    const haze::Vec3 eye{e[0], e[1], e[2]}, dir{d[0], d[1], d[2]};
    // The checks of a query line, in its words (t1 may be +inf: "inf" in a query).
    const char* bad = nullptr;
    if (!std::isfinite(e[0]) || !std::isfinite(e[1]) || !std::isfinite(e[2])) bad = "eye: expected a finite number";
    else if (!std::isfinite(d[0]) || !std::isfinite(d[1]) || !std::isfinite(d[2])) bad = "dir: expected a finite number";
    else if (haze::length(dir) == 0) bad = "dir: must not be the zero vector";
    else if (!std::isfinite(t0)) bad = "t0: expected a finite number";
    else if (std::isnan(t1) || t1 == -std::numeric_limits<double>::infinity()) bad = "t1: expected a finite number";
    else if (t0 < 0) bad = "t0: must be ≥ 0";
    else if (t1 < t0) bad = "t1: must be ≥ t0 (or \"inf\")";
    if (bad) return "row " + std::to_string(i) + ": " + bad;
    const auto v = haze::cli::evaluate_segment(*b.method, b.setup, eye, dir, t0, t1);
    L[i] = v.L;
    B[i] = v.bound;
  }
  return "";
}

py::tuple segments(const Array& eye, const Array& dir, const Array& t0, const Array& t1, const py::object& light,
                   const py::object& medium, const std::string& method, const py::object& tol) {
  SegmentBatch b = prepare_batch(eye, dir, t0, t1, light, medium, method, tol);
  py::array_t<double> L(b.n), B(b.n);
  const std::string bad = run_batch(b, L.mutable_data(), B.mutable_data());
  if (!bad.empty()) throw Error(bad);
  return py::make_tuple(L, B);
}

// The benchmark's reference (tools/bench_python.py): the C++ loop of segments() alone, its wall
// time in seconds, without the conversions around it.
double segments_seconds(const Array& eye, const Array& dir, const Array& t0, const Array& t1, const py::object& light,
                        const py::object& medium, const std::string& method, const py::object& tol) {
  SegmentBatch b = prepare_batch(eye, dir, t0, t1, light, medium, method, tol);
  std::vector<double> L(static_cast<std::size_t>(b.n)), B(static_cast<std::size_t>(b.n));
  const auto start = std::chrono::steady_clock::now();
  const std::string bad = run_batch(b, L.data(), B.data());
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (!bad.empty()) throw Error(bad);
  return s;
}

// Channels of an image as (height, width) float32 arrays.
py::dict channel_dict(int width, int height, const std::vector<std::string>& names, const std::vector<float>& pixels) {
  py::dict out;
  const std::size_t c = names.size();
  for (std::size_t k = 0; k < c; ++k) {
    py::array_t<float> a({height, width});
    float* o = a.mutable_data();
    const std::size_t n = static_cast<std::size_t>(width) * height;
    for (std::size_t i = 0; i < n; ++i) o[i] = pixels[i * c + k];
    out[py::str(names[k])] = a;
  }
  return out;
}

struct PyScene {
  haze::renderer::Scene scene;
  std::string path;
};

py::dict render(const PyScene& s, int spp, const std::string& method, const std::string& shadows,
                const std::optional<std::vector<int>>& crop, std::uint64_t seed, int threads) {
  haze::renderer::RenderOptions opt;
  opt.method = method;
  opt.shadows = shadows;
  opt.spp = spp;
  opt.seed = seed;
  opt.threads = threads;
  if (crop) {
    if (crop->size() != 4) throw Error("crop: expected (x0, x1, y0, y1), four integers (pixels)");
    opt.has_crop = true;
    opt.crop = {(*crop)[0], (*crop)[1], (*crop)[2], (*crop)[3]};
  }
  std::unique_ptr<haze::renderer::Integrator> integrator;
  try {
    py::gil_scoped_release release;  // builds the ray-tracing scene (Embree, shadow volumes)
    integrator = std::make_unique<haze::renderer::Integrator>(s.scene, method, shadows);
  } catch (const std::exception& e) {
    throw Error(e.what());
  }
  std::atomic<bool> cancel{false};
  opt.cancel = &cancel;
  haze::renderer::Frame frame;
  {
    // Render on a worker thread while this one, holding the GIL only briefly, checks for
    // Ctrl-C (Python's SIGINT handler only sets a flag): cancel, wait, raise KeyboardInterrupt.
    py::gil_scoped_release release;
    auto job = std::async(std::launch::async, [&] { return haze::renderer::render(*integrator, opt); });
    while (job.wait_for(std::chrono::milliseconds(50)) != std::future_status::ready) {
      py::gil_scoped_acquire acquire;
      if (PyErr_CheckSignals() != 0) {
        cancel.store(true);
        {
          py::gil_scoped_release again;
          job.wait();
        }
        throw py::error_already_set();
      }
    }
    try {
      frame = job.get();
    } catch (const std::exception& e) {
      throw Error(e.what());
    }
  }
  py::dict out = channel_dict(frame.window.width(), frame.window.height(), frame.channels, frame.pixels);
  return out;
}

#ifdef HAZE_PYTHON_FIT
// haze fit PROFILE --tol TOL [--order N] [--max-order M] [--phase], the Legendre form: the fitted
// function (read back from the very file text haze fit writes) and the report.
py::tuple fit(const std::string& profile_path, double tol, std::optional<int> order, int max_order, bool phase) {
  namespace hf = haze::fit;
  hf::DistributionInfo info;
  info.source_file = profile_path;
  info.phase = phase;
  info.options.tolerance = tol;
  if (order) info.options.order = *order;
  info.options.max_order = max_order;
  if (!(tol > 0)) throw Error("tol: expected a positive number");
  if (max_order < 0 || max_order > hf::max_distribution_order || (order && (*order < 0 || *order > hf::max_distribution_order)))
    throw Error("order, max_order: expected 0 to " + std::to_string(hf::max_distribution_order));
  hf::SymmetricProfile profile;
  std::vector<std::string> notes;
  hf::FitResult result;
  std::string text;
  {
    py::gil_scoped_release release;
    try {
      if (phase) {
        profile = hf::parse_phase_table(hf::read_file_bytes(profile_path), profile_path);
        info.source_format = "CSV phase table";
      } else {
        const hf::Photometry p = hf::read_profile(profile_path);
        notes = p.notes;
        profile = hf::azimuthal_average(p);
        info.source_format = p.format;
        info.asymmetry = profile.asymmetry;
      }
    } catch (const haze::input::ParseError& e) {
      throw Error(e.report());
    } catch (const std::exception& e) {
      throw Error(e.what());
    }
    double peak = 0;
    for (double v : profile.value) peak = std::max(peak, v);
    info.peak_candela = peak;
    if (!(peak > 0)) throw Error(profile_path + ": the profile is zero everywhere");
    if (info.options.order >= static_cast<int>(profile.theta_deg.size()))
      throw Error(profile_path + ": --order " + std::to_string(info.options.order) + " needs more than the profile's " +
                  std::to_string(profile.theta_deg.size()) + " angles");
    const auto start = std::chrono::steady_clock::now();
    try {
      result = hf::fit_legendre(profile, info.options);
    } catch (const std::invalid_argument& e) {
      throw Error(profile_path + ": " + e.what());
    }
    info.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    text = hf::distribution_json(result, info);
  }
  const auto file = haze::input::parse_distribution_file(text, profile_path);
  haze::input::Function f{haze::input::to_piecewise_cosine(file), "fit " + profile_path,
                          phase ? -1.0 : file.watt_per_sr, false};
  py::dict report;
  report["order"] = result.order;
  report["met_tolerance"] = result.met_tolerance;
  report["rms_error"] = result.rms_error;
  report["max_error"] = result.max_error;
  report["rms_error_sphere"] = result.rms_error_sphere;
  report["flux_error"] = result.flux_error;
  report["min_over_peak"] = result.min_over_peak;
  report["peak"] = result.peak;
  report["legendre"] = result.legendre;
  report["orders_tried"] = result.orders_tried;
  report["seconds"] = info.seconds;
  report["notes"] = notes;
  report["theta_deg"] = py::array_t<double>(static_cast<py::ssize_t>(profile.theta_deg.size()), profile.theta_deg.data());
  report["value"] = py::array_t<double>(static_cast<py::ssize_t>(profile.value.size()), profile.value.data());
  report["json"] = text;
  py::object fn = phase ? py::cast(PhaseFunction{{f}}) : py::cast(DistributionFunction{{f}});
  return py::make_tuple(fn, report);
}
#endif

}  // namespace

PYBIND11_MODULE(haze, m) {
  m.doc() = "haze: single scattering in fog in closed form (docs/python.md)";
  static py::exception<Error> error(m, "Error", PyExc_ValueError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const Error& e) {
      PyErr_SetString(error.ptr(), e.what());
    } catch (const haze::renderer::SceneError& e) {
      PyErr_SetString(error.ptr(), e.what());
    } catch (const nlohmann::json::exception& e) {
      PyErr_SetString(error.ptr(), e.what());
    }
  });

  m.def("segments", &segments, py::arg("eye"), py::arg("dir"), py::arg("t0"), py::arg("t1"), py::kw_only(),
        py::arg("light"), py::arg("medium"), py::arg("method") = "closed-form", py::arg("tol") = py::none(),
        "Single scattering along the segments [t0, t1] of the rays eye + t·dir (eye, dir: (n, 3) or (3,); "
        "t0, t1: (n,) or numbers, t1 may be inf) from one light in one medium, given as the \"light\" and "
        "\"medium\" objects of a haze airlight query. Returns (L, B): the radiance and the bound of its mixed "
        "error, (n,) arrays, the numbers haze airlight prints. Raises haze.Error.");
  m.def("_segments_seconds", &segments_seconds, py::arg("eye"), py::arg("dir"), py::arg("t0"), py::arg("t1"),
        py::kw_only(), py::arg("light"), py::arg("medium"), py::arg("method") = "closed-form",
        py::arg("tol") = py::none(), "Benchmark helper: wall time of segments()'s C++ loop alone, in seconds.");

  py::class_<PhaseFunction>(m, "Phase", "A phase function Φ(μ) in 1/sr, from the grammar of scenes and queries.")
      .def(py::init([](const py::object& v) { return PhaseFunction{{read_function(v, true)}}; }), py::arg("description"))
      .def("__call__", [](const PhaseFunction& f, const Array& x) { return evaluate_function(f, x); }, py::arg("mu"), "Φ at the cosines mu (any shape, in [-1, 1]).")
      .def_property_readonly("order", [](const PhaseFunction& f) { return f.f.f.order(); })
      .def_property_readonly("max", [](const PhaseFunction& f) { return f.f.f.max_abs(); })
      .def_property_readonly("name", [](const PhaseFunction& f) { return f.f.name; })
      .def("__repr__", [](const PhaseFunction& f) { return "haze.Phase('" + f.f.name + "')"; });
  py::class_<DistributionFunction>(m, "Distribution", "A light distribution D(ς), unitless, from the grammar of scenes and queries.")
      .def(py::init([](const py::object& v) { return DistributionFunction{{read_function(v, false)}}; }),
           py::arg("description"))
      .def("__call__", [](const DistributionFunction& f, const Array& x) { return evaluate_function(f, x); }, py::arg("cos"), "D at the cosines (any shape, in [-1, 1]).")
      .def_property_readonly("order", [](const DistributionFunction& f) { return f.f.f.order(); })
      .def_property_readonly("max", [](const DistributionFunction& f) { return f.f.f.max_abs(); })
      .def_property_readonly("name", [](const DistributionFunction& f) { return f.f.name; })
      .def_property_readonly("intensity",
                             [](const DistributionFunction& f) -> py::object {
                               if (f.f.watt_per_sr < 0) return py::none();
                               return py::float_(f.f.watt_per_sr);
                             },
                             "A haze fit file's intensity in W/sr, else None.")
      .def("__repr__", [](const DistributionFunction& f) { return "haze.Distribution('" + f.f.name + "')"; });

  py::class_<PyScene>(m, "Scene", "A scene read by haze.load_scene.")
      .def_property_readonly("path", [](const PyScene& s) { return s.path; })
      .def_property_readonly("resolution",
                             [](const PyScene& s) { return py::make_tuple(s.scene.camera.width, s.scene.camera.height); })
      .def_property_readonly("lights", [](const PyScene& s) { return s.scene.lights.size(); })
      .def("render", &render, py::kw_only(), py::arg("spp") = 1, py::arg("method") = "closed-form",
           py::arg("shadows") = "exact", py::arg("crop") = py::none(), py::arg("seed") = 0, py::arg("threads") = 0,
           "Renders as haze render does (same options); returns {channel: (h, w) float32 array} with the "
           "channels of its EXR (R, G, B, medium.*, surface.*, Z, lit_intervals, lit_fraction.L<i>, "
           "shadow_boundaries.L<i>). Releases the GIL; Ctrl-C stops it (KeyboardInterrupt).");
  m.def("load_scene", [](const std::string& path) {
        PyScene s;
        {
          py::gil_scoped_release release;  // meshes and glTF buffers can take a while
          s.scene = haze::renderer::load_scene(path);
        }
        s.path = path;
        return s;
      }, py::arg("path"), "Reads a scene file (TOML or glTF); raises haze.Error with haze render's message.");
#ifdef HAZE_PYTHON_FIT
  m.def("fit", &fit, py::arg("profile"), py::kw_only(), py::arg("tol") = 0.01, py::arg("order") = py::none(),
        py::arg("max_order") = 128, py::arg("phase") = false,
        "haze fit PROFILE --tol TOL (Legendre form): returns (Distribution, or Phase with phase=True; report "
        "dict: order, met_tolerance, rms_error, max_error, flux_error, ..., legendre, theta_deg and value (the "
        "azimuthally averaged profile), json (the file haze fit writes)). Raises haze.Error.");
#endif
  m.def("read_image", [](const std::string& path) {
        haze::images::Image im;
        try {
          im = haze::images::read_image(path);
        } catch (const std::exception& e) {
          throw Error(e.what());
        }
        return channel_dict(im.width, im.height, im.channels, im.pixels);
      }, py::arg("path"), "An image file's channels as {name: (h, w) float32 array} (an EXR of haze render).");
}
