#include "jawsim/base/g17.hpp"

#include <charconv>

namespace jawsim {

void append_g17(std::string& out, double x) {
  char buf[kG17MaxChars + 8];
  const std::to_chars_result r =
      std::to_chars(buf, buf + sizeof buf, x, std::chars_format::general, 17);
  out.append(buf, r.ptr);
}

void append_int(std::string& out, long long n) {
  char buf[24];
  const std::to_chars_result r = std::to_chars(buf, buf + sizeof buf, n);
  out.append(buf, r.ptr);
}

}  // namespace jawsim
