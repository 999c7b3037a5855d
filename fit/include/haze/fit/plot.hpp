#pragma once
// A polar plot of a profile against its fit, written as an image through OpenImageIO.
#include <string>

#include "haze/fit/fit.hpp"
#include "haze/fit/spherical_fit.hpp"
#include "haze/fit/symmetric.hpp"

namespace haze::fit {

// Draws, on a white square of `size` pixels (≥ 64): grey circles at 25/50/75/100% of the peak
// and grey rays every 30°; the profile's nodes as blue dots and the fitted curve as a red line,
// with the axis (θ = 0) pointing down and the curve mirrored left/right. The radius is the value
// relative to the peak (values below 0 are drawn at the centre). The format follows the file
// extension (.png, .exr, ...). Throws std::runtime_error with OpenImageIO's message on failure.
void write_polar_plot(const std::string& path, const SymmetricProfile& profile, const FitResult& fit,
                      int size = 800);

// The plot of a spherical (asymmetric) fit, 1700 × 900 pixels: a title line (`title`, then the
// degree, RMS and maximum error, the peak in cd and the pre-lift minimum); on the left, polar
// curves of three plane pairs (C = 0/180, 90/270 and the plane of the peak, or 45/225; the
// nearest unfolded planes of the grid), γ = 0 pointing down, the plane on the right half and its
// opposite on the left, measured nodes as dots and the fit as a line in the same colour, rings at
// 25/50/75/100% of the peak labelled in candela, and a legend; on the right, the error
// (fit − data)/peak over (C, γ) at the grid's nodes (nearest node per pixel; implied zeros
// included) in a blue–white–red map scaled to ± the maximum error, with a labelled colour bar and
// axes (for type B/A grids, the native plane and polar angles). Throws std::runtime_error with
// OpenImageIO's message on failure.
void write_spherical_plot(const std::string& path, const SphereGrid& grid, const SphericalFitResult& fit,
                          const std::string& title);

}  // namespace haze::fit
