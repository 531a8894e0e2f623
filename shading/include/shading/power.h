// power.h: the specular exponent x^e of the lit programs (bump and env scenes).
//
// SpecularPow::kExact (the default) is std::pow in scalar instances and xsimd::pow in
// SIMD ones. SpecularPow::kSquaring (opt-in, --fast-pow) uses repeated squaring for
// integral e in [0, 1024] (30 = 4 squarings and 3 products, 32 = 5 squarings; its
// relative error grows about linearly with e: measured in tests/shading_bump_test.cpp
// and tests/shading_env_test.cpp) and pow for every other e.
#pragma once

#include <cmath>
#include <cstdint>

#include "lanes/lanes.h"

namespace shading {

/// How the specular exponent is evaluated.
enum class SpecularPow : uint8_t { kExact, kSquaring };

/// x^e for x >= 0 (the programs clamp it): exact pow, or repeated squaring for
/// integral e (SpecularPow::kSquaring).
template <class F>
inline F specular_power(F x, float e, SpecularPow mode) {
  if (mode == SpecularPow::kSquaring && e >= 0.f && e <= 1024.f && e == std::floor(e)) {
    F r = F(1.f), b = x;
    for (unsigned k = unsigned(e); k; k >>= 1) {
      if (k & 1u) r = r * b;
      b = b * b;
    }
    return r;
  }
  return lanes::pow_non_negative(x, F(e));
}

}  // namespace shading
