#pragma once
/// \file g17.hpp
/// printf's "%.17g" (every double to its round-trip digits), fast: C++17's
/// std::to_chars with a precision formats "as if by printf in the C locale" with that
/// conversion, so the bytes are the same (tested against snprintf), at a fraction of
/// the cost of glibc's vfprintf, which took 8 % of a rig-only chew.json run writing
/// bodies.obj's 21,000 coordinates.

#include <string>

namespace jawsim {

/// Longest "%.17g" of a double: sign, 17 digits, point, "e-308" (and "-nan").
inline constexpr int kG17MaxChars = 25;

/// Appends x formatted as "%.17g" to `out`.
void append_g17(std::string& out, double x);
/// Appends the decimal digits of n (as "%d").
void append_int(std::string& out, long long n);

}  // namespace jawsim
