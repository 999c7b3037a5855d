#pragma once
// Every segment method by its command-line name: the closed form and its competitors, for
// `haze airlight`'s "method", `haze render --method`, `haze study` and `haze bench`.
#include <memory>
#include <string>
#include <string_view>

#include "haze/airlight/method.hpp"
#include "haze/airlight/piecewise.hpp"

namespace haze::methods {

// Creates a method from its name: closed-form, closed-form:TOL, paper, sun2005[:N], taylor:K, gauss:N,
// raymarch:N, raymarch-angle:N, mc[-equiangular|-distance|-mis]:N, graded:TOL, gk:TOL.
// Throws std::invalid_argument with a message listing the valid names when `name` is
// unknown, or naming the range when its parameter is out of range.
std::unique_ptr<airlight::SegmentMethod> make_method(std::string_view name);

// The method name for `method` run at requested mixed error `tol` (conventions §3), as
// haze airlight's "tol" and haze render's --tolerance give it: a family that takes a
// tolerance ("closed-form", "graded", "gk") becomes "family:TOL".
// Throws std::invalid_argument with a sentence when tol is outside [1e-14, 0.1], when the
// name already carries its tolerance ("graded:1e-6"), or for a method whose accuracy is set
// by a count (gauss:N, raymarch:N, mc:N, taylor:K, sun2005, paper).
std::string with_tolerance(std::string_view method, double tol);

// The piecewise wrapper (piecewise.hpp) over the method of that name; throws as make_method.
std::unique_ptr<airlight::PiecewiseMethod> make_piecewise_method(std::string_view name);

}  // namespace haze::methods
