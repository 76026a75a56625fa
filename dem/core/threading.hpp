#pragma once
// Thread helpers of the DEM loops: the thread's id and its share of a loop
// whose cost per particle is uneven.
#include <omp.h>

#include <cstddef>
#include <utility>

namespace bionicwear::dem {

inline int thread_id() { return omp_get_thread_num(); }

// Thread t's share [lo, hi) of the particles 0 .. n-1 when the loop's cost
// is uneven (a chute's near-wall particles sit together after a re-sort):
// contiguous and in thread order, so that per-thread buffers joined in
// thread order are in particle order (the wear booking, the candidate
// lists), split where the cost `cum(i)` of particles 0 .. i-1 (non-
// decreasing) reaches t / nt of the total.  Every thread computes the same
// boundaries, so neighbours' shares meet exactly.  `fractions` (nt + 1
// non-decreasing values from 0 to 1), when given, replace the even split
// points s / nt: a thread that ran slower gets less.
template <class Cum>
std::pair<size_t, size_t> thread_range(size_t n, int t, int nt, const Cum& cum, const double* fractions = nullptr) {
  if (nt <= 1) return {0, n};
  const double total = cum(n);
  auto split = [&](int s) -> size_t {
    if (s <= 0) return 0;
    if (s >= nt) return n;
    const double target = total * (fractions ? fractions[s] : static_cast<double>(s) / nt);
    size_t a = 0, b = n;  // the first i with cum(i) >= target
    while (a < b) {
      const size_t m = a + (b - a) / 2;
      if (cum(m) < target)
        a = m + 1;
      else
        b = m;
    }
    return a;
  };
  return {split(t), split(t + 1)};
}

}  // namespace bionicwear::dem
