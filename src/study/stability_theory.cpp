#include "jawsim/study/stability_theory.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace jawsim {

std::complex<double> amplification(Method method, std::complex<double> z) {
  // Horner form of sum_{k <= p} z^k / k!.
  const int p = method_order(method);
  std::complex<double> r = 1.0;
  for (int k = p; k >= 1; --k) r = 1.0 + z * r / static_cast<double>(k);
  return r;
}

namespace {

// The mode eigenvalue per unit omega with the largest |R| growth: for zeta < 1 the
// complex pair (either member: |R| is symmetric under conjugation), for zeta >= 1 the
// faster real root.
std::complex<double> unit_eigenvalue(double zeta) {
  if (zeta < 1.0) return {-zeta, std::sqrt(1.0 - zeta * zeta)};
  return {-(zeta + std::sqrt(zeta * zeta - 1.0)), 0.0};
}

// |R(y e)|^2 - 1 as the polynomial sum_{m >= 1} c_m y^m, with
//   c_m = sum_{j + k = m} Re(e^j conj(e)^k) / (j! k!),
// so that no cancellation against the 1 hides the growth of a weakly unstable mode
// (undamped midpoint: y^4 / 4, far below roundoff of 1 at small y). Returns the value
// and, in `magnitude`, sum |c_m y^m| to judge roundoff against.
double growth_polynomial(Method method, double y, std::complex<double> e, double* magnitude) {
  const int p = method_order(method);
  double a[5] = {1.0, 1.0, 0.5, 1.0 / 6.0, 1.0 / 24.0};  // 1 / k!
  std::complex<double> e_pow[5] = {1.0, e, e * e, e * e * e, e * e * e * e};
  double value = 0.0, size = 0.0, y_pow = 1.0;
  for (int m = 1; m <= 2 * p; ++m) {
    y_pow *= y;
    double c = 0.0;
    for (int j = std::max(0, m - p); j <= std::min(m, p); ++j) {
      c += a[j] * a[m - j] * (e_pow[j] * std::conj(e_pow[m - j])).real();
    }
    value += c * y_pow;
    size += std::abs(c * y_pow);
  }
  if (magnitude) *magnitude = size;
  return value;
}

// ln |R(y e)| per step.
double log_growth_per_step(Method method, double y, std::complex<double> e) {
  return 0.5 * std::log1p(growth_polynomial(method, y, e, nullptr));
}

// Bisects f(y) >= 0 on [lo, hi] with f(lo) < 0 <= f(hi), geometrically.
template <class F>
double bisect_up(F f, double lo, double hi) {
  for (int it = 0; it < 200 && hi / lo > 1.0 + 1e-14; ++it) {
    const double mid = std::sqrt(lo * hi);
    (f(mid) >= 0.0 ? hi : lo) = mid;
  }
  return std::sqrt(lo * hi);
}

// The first y in (y_min, y_max] where f turns >= 0, scanning up by 0.5% steps and
// bisecting the crossing; y_max when it never does.
template <class F>
double first_crossing(F f, double y_min, double y_max) {
  double lo = y_min;
  if (f(lo) >= 0.0) return 0.0;
  for (double y = y_min * 1.005; y <= y_max; y *= 1.005) {
    if (f(y) >= 0.0) return bisect_up(f, lo, y);
    lo = y;
  }
  return y_max;
}

}  // namespace

double stable_h_omega(Method method, double damping_ratio) {
  const std::complex<double> e = unit_eigenvalue(std::max(damping_ratio, 0.0));
  // Unstable where |R|^2 - 1 is positive beyond the roundoff of its terms.
  auto growth = [&](double y) {
    double size = 0.0;
    const double g = growth_polynomial(method, y, e, &size);
    return g - 1e-14 * size;
  };
  return first_crossing(growth, 1e-6, 100.0);
}

double stable_step_s(Method method, double omega_rad_s, double damping_ratio) {
  return omega_rad_s > 0.0 ? stable_h_omega(method, damping_ratio) / omega_rad_s : 0.0;
}

double stable_step_s(Method method, const ModeShape& mode) {
  if (mode.omega_rad_s > 0.0) return stable_step_s(method, mode.omega_rad_s, mode.damping_ratio);
  if (mode.damping_rate_1_s > 0.0) return stable_h_omega(method, 1.0) / mode.damping_rate_1_s;
  return std::numeric_limits<double>::infinity();
}

double stable_step_s(Method method, const LatticeSpectrum& spectrum) {
  double h = std::numeric_limits<double>::infinity();
  for (const ModeShape& m : extremal_modes(spectrum)) h = std::min(h, stable_step_s(method, m));
  return h;
}

double growth_step_s(Method method, double omega_rad_s, double damping_ratio, double duration_s,
                     double factor) {
  if (!(omega_rad_s > 0.0 && duration_s > 0.0 && factor > 1.0)) return 0.0;
  const std::complex<double> e = unit_eigenvalue(std::max(damping_ratio, 0.0));
  const double log_factor = std::log(factor);
  // ln growth over T = (T / h) ln|R(h mu)| = (omega T / y) ln|R(y e)|, y = h omega.
  auto excess = [&](double y) {
    return omega_rad_s * duration_s / y * log_growth_per_step(method, y, e) - log_factor;
  };
  return first_crossing(excess, 1e-6, 100.0) / omega_rad_s;
}

}  // namespace jawsim
