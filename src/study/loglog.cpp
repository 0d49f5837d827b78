#include "jawsim/study/loglog.hpp"

#include <cmath>

namespace jawsim {

LogLogFit fit_loglog(const std::vector<double>& x, const std::vector<double>& y) {
  LogLogFit fit;
  double sx = 0.0, sy = 0.0, sxx = 0.0, sxy = 0.0, syy = 0.0;
  for (std::size_t i = 0; i < x.size() && i < y.size(); ++i) {
    if (!(x[i] > 0.0 && y[i] > 0.0 && std::isfinite(x[i]) && std::isfinite(y[i]))) continue;
    const double u = std::log10(x[i]), v = std::log10(y[i]);
    sx += u;
    sy += v;
    sxx += u * u;
    sxy += u * v;
    syy += v * v;
    ++fit.points;
  }
  if (fit.points < 2) return fit;
  const double n = fit.points;
  const double var_x = sxx - sx * sx / n, var_y = syy - sy * sy / n, cov = sxy - sx * sy / n;
  if (!(var_x > 0.0)) return fit;
  fit.slope = cov / var_x;
  fit.intercept = (sy - fit.slope * sx) / n;
  fit.r_squared = var_y > 0.0 ? cov * cov / (var_x * var_y) : 1.0;
  return fit;
}

double interpolate_loglog(double x0, double y0, double x1, double y1, double x) {
  const double u0 = std::log(x0), u1 = std::log(x1);
  if (u1 == u0) return std::sqrt(y0 * y1);
  const double s = (std::log(x) - u0) / (u1 - u0);
  return std::exp(std::log(y0) + s * (std::log(y1) - std::log(y0)));
}

}  // namespace jawsim
