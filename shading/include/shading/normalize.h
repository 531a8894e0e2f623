// normalize.h: normalization that maps a zero vector to zero instead of NaN.
#pragma once

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include "lanes/lanes.h"

namespace shading {

/// 1 / |a| (rsqrt_fast when fast), 0 for a zero vector: normalize_or_zero's factor.
template <class F>
inline F inv_length_or_zero(const lanes::Vec3<F>& a, bool fast) {
  const F d = lanes::dot(a, a);
  return lanes::select(d > F(0.f), fast ? lanes::rsqrt_fast(d) : lanes::rsqrt(d), F(0.f));
}
/// lanes::normalize(a, fast), except that a vector of length 0 gives 0, not NaN:
/// a degenerate direction then contributes no light. Any other vector gives the
/// same bits as lanes::normalize, also where the caller's arithmetic fuses the
/// products a * (1 / |a|) into an FMA: the select is on the factor, so the product
/// stays the last operation, as in lanes::normalize (selecting the product instead
/// kept l + e from fusing and moved bump colours by an ulp).
template <class F>
inline lanes::Vec3<F> normalize_or_zero(const lanes::Vec3<F>& a, bool fast) {
  return a * inv_length_or_zero(a, fast);
}

/// glm::normalize, except that a zero vector gives 0.
inline glm::vec3 normalize_or_zero(const glm::vec3& a) {
  return glm::dot(a, a) > 0.f ? glm::normalize(a) : glm::vec3(0.f);
}

}  // namespace shading
