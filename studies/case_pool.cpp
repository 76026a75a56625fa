#include "studies/case_pool.hpp"

#include <omp.h>

#include <algorithm>
#include <mutex>
#include <thread>
#include <vector>

namespace bionicwear::studies {

int ThreadShare::threads_now() const {
  if (!busy) return 0;
  return std::max(1, total / std::max(1, busy->load()));
}

std::exception_ptr run_case_pool(std::size_t n, int jobs,
                                 const std::function<void(std::size_t, const ThreadShare&)>& task,
                                 const std::function<void(std::size_t, const std::exception&)>& on_error) {
  const int threads_total = omp_get_max_threads();
  const int threads_per_job = std::max(1, threads_total / jobs);
  std::atomic<std::size_t> next{0};
  std::atomic<int> busy{jobs};
  const ThreadShare share = jobs > 1 ? ThreadShare{&busy, threads_total} : ThreadShare{};
  std::exception_ptr error;
  std::mutex error_mu;
  auto worker = [&] {
    for (std::size_t i = next++; i < n; i = next++) {
      if (jobs > 1) omp_set_num_threads(threads_per_job);
      try {
        task(i, share);
      } catch (const std::exception& e) {
        std::lock_guard<std::mutex> lock(error_mu);
        if (!error) error = std::current_exception();
        if (on_error) on_error(i, e);
      } catch (...) {
        std::lock_guard<std::mutex> lock(error_mu);
        if (!error) error = std::current_exception();
      }
    }
    busy.fetch_sub(1);  // no case left for this worker: its threads go to the others
  };
  if (jobs == 1) {
    worker();
  } else {
    std::vector<std::thread> pool;
    for (int j = 0; j < jobs; ++j) pool.emplace_back(worker);
    for (auto& t : pool) t.join();
  }
  return error;
}

}  // namespace bionicwear::studies
