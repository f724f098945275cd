#pragma once
// The k-th smallest of a handful of floats without data-dependent branches. The
// initializer's neighbour regularization (DSO's optReg) takes the median of up to 10
// neighbours' inverse depths for every point after every accepted step; std::nth_element
// on so few values is mostly mispredicted branches (15 % of an initializer frame in perf).
// Here every value's rank is counted against all the others in one SIMD pass, and the value
// whose rank interval holds k is the result: the same value std::nth_element leaves at
// position k, ties included.

#include <cstdint>

namespace mgso {

inline constexpr int kMaxOrderStatisticValues = 16;

// The value of 0-based rank k among values[0..m), 1 ≤ m ≤ kMaxOrderStatisticValues,
// 0 ≤ k < m (unchecked: it runs per point in an inner loop). The values must not be NaN.
inline float ValueOfRank(const float* values, int m, int k) {
  typedef float F16 __attribute__((vector_size(kMaxOrderStatisticValues * sizeof(float))));
  typedef std::int32_t I16
      __attribute__((vector_size(kMaxOrderStatisticValues * sizeof(std::int32_t))));
  constexpr float kInfinity = __builtin_inff();
  F16 v;
  for (int j = 0; j < kMaxOrderStatisticValues; ++j) v[j] = j < m ? values[j] : kInfinity;
  // Lane j counts the values below v_j and the values equal to it (itself included); the
  // padding lanes hold +∞ and so count m values below them, never a rank below m.
  I16 less{};
  I16 equal{};
  for (int i = 0; i < m; ++i) {
    less -= v > values[i];  // a true comparison is −1 in every lane it holds
    equal -= v == values[i];
  }
  const I16 holds_k = (less <= k) & (less + equal > k);
  // Every lane that holds k has the same value; take the largest of them (−∞ elsewhere).
  const F16 picked = holds_k ? v : F16{} - kInfinity;
  float result = picked[0];
  for (int j = 1; j < kMaxOrderStatisticValues; ++j)
    result = picked[j] > result ? picked[j] : result;
  return result;
}

}  // namespace mgso
