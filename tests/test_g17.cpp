// append_g17 writes the bytes of printf's "%.17g" (jawsim/base/g17.hpp): checked against
// snprintf itself on values of every kind a jawsim output holds (floats widened as
// assimp's vertices are, doubles from the whole exponent range, integers, halfway
// cases, subnormals, zeros of both signs, infinities and NaN).

#include "jawsim/base/g17.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>
#include <random>
#include <string>

namespace jawsim {
namespace {

std::string printf_g17(double x) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  return buf;
}

std::string ours(double x) {
  std::string s = "prefix ";
  append_g17(s, x);
  return s.substr(7);
}

TEST(G17, MatchesPrintfOnSpecialValues) {
  const double values[] = {0.0,
                           -0.0,
                           1.0,
                           -1.0,
                           0.1,
                           1.0 / 3.0,
                           0.05,
                           1e-5,
                           1e-4,
                           123456789012345678.0,
                           1e16,
                           1e17,
                           1e21,
                           std::numeric_limits<double>::max(),
                           std::numeric_limits<double>::min(),
                           std::numeric_limits<double>::denorm_min(),
                           std::numeric_limits<double>::epsilon(),
                           std::numeric_limits<double>::infinity(),
                           -std::numeric_limits<double>::infinity(),
                           std::numeric_limits<double>::quiet_NaN(),
                           0.5,
                           2.5,
                           static_cast<double>(0.05f),
                           0.033333333333333333};
  for (double x : values) EXPECT_EQ(ours(x), printf_g17(x)) << "bits of " << printf_g17(x);
}

TEST(G17, MatchesPrintfOnRandomDoublesAndFloats) {
  std::mt19937_64 rng(20261217);
  int checked = 0;
  for (int k = 0; k < 200000; ++k) {
    const std::uint64_t bits = rng();
    double x;
    std::memcpy(&x, &bits, sizeof x);  // any bit pattern: every exponent, NaNs too
    const float f = static_cast<float>(std::ldexp(static_cast<double>(rng() % 2000001) - 1e6, -20));
    const double mesh_like = static_cast<double>(f);  // a vertex as assimp hands it over
    for (double v : {x, mesh_like, static_cast<double>(rng() % 100000) / 1000.0}) {
      ASSERT_EQ(ours(v), printf_g17(v)) << "at k = " << k;
      ++checked;
    }
  }
  EXPECT_EQ(checked, 600000);
}

TEST(G17, AppendIntMatchesPrintf) {
  for (long long n :
       {0LL, 1LL, -1LL, 9LL, 10LL, 2147483647LL, -2147483648LL, 9223372036854775807LL}) {
    std::string s;
    append_int(s, n);
    char buf[32];
    std::snprintf(buf, sizeof buf, "%lld", n);
    EXPECT_EQ(s, buf);
  }
}

}  // namespace
}  // namespace jawsim
