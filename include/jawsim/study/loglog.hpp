#pragma once
/// \file loglog.hpp
/// Straight lines on log-log axes: fitted exponents (convergence orders, scaling) and
/// interpolation along a measured curve (cost at a given error).

#include <vector>

namespace jawsim {

/// log10 y = intercept + slope log10 x, by least squares over the points.
struct LogLogFit {
  double slope = 0.0;
  double intercept = 0.0;
  double r_squared = 0.0;  ///< of the fit in log space
  int points = 0;          ///< used (positive and finite x and y only)
};

/// Fits the positive, finite points; fewer than two give points < 2 and slope 0.
LogLogFit fit_loglog(const std::vector<double>& x, const std::vector<double>& y);

/// y at x on the segment (x0, y0)-(x1, y1), straight on log-log axes.
double interpolate_loglog(double x0, double y0, double x1, double y1, double x);

}  // namespace jawsim
