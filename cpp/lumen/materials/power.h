// x^n for the empirical models' exponents (Phong's (R·V)^n, Blinn's (N·H)^n), x in [0, 1].
// An integer n up to 2^16 (the usual case) is raised by binary exponentiation in double
// precision: about n·1e-16 relative error before the one rounding to float, so the result is the
// correctly rounded x^n (std::pow's float result is within 1 ulp of it), and the same sequence
// of operations is vectorised in the batched lighting (batched_lighting.cpp), bit for bit.
// Other exponents go to std::pow.
#pragma once
#include <cmath>
#include <cstdint>

namespace lumen {

inline constexpr float kMaxIntegerExponent = 65536.0f;

// n's value when it is a whole number in [0, 2^16], else -1.
inline int32_t integer_exponent(float n) {
  return n >= 0.0f && n <= kMaxIntegerExponent && n == std::floor(n) ? int32_t(n) : -1;
}

// x^m by squaring, in double: the bits of m from the lowest.
inline double power_by_squaring(double x, int32_t m) {
  double r = 1.0;
  for (; m != 0; m >>= 1) {
    if (m & 1) r *= x;
    x *= x;
  }
  return r;
}

inline float power(float x, float n) {
  const int32_t m = integer_exponent(n);
  return m >= 0 ? float(power_by_squaring(double(x), m)) : std::pow(x, n);
}

}  // namespace lumen
