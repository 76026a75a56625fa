#pragma once
// Independent cases run side by side: `jobs` workers take the next case in
// turn, each with its share of the OpenMP threads (the DEM is bitwise
// independent of the thread count, so the split changes the wall time
// only).  Shared by the studies and the life studies.
#include <atomic>
#include <cstddef>
#include <exception>
#include <functional>

namespace bionicwear::studies {

/// A worker's view of the pool: `busy` counts the workers still running a
/// case, and a case may take total / busy threads once the others are done.
struct ThreadShare {
  const std::atomic<int>* busy = nullptr;
  int total = 1;
  /// The threads a case may use now (>= 1); 0 without a pool.
  int threads_now() const;
};

/// Runs task(i, share) for every i in [0, n) on `jobs` workers (the calling
/// thread alone when jobs == 1; `share` is then empty).  A task that throws
/// does not stop the others: `on_error(i, e)` is called under a lock, and
/// the first exception is returned (null when every task succeeded).
std::exception_ptr run_case_pool(std::size_t n, int jobs,
                                 const std::function<void(std::size_t, const ThreadShare&)>& task,
                                 const std::function<void(std::size_t, const std::exception&)>& on_error = {});

}  // namespace bionicwear::studies
