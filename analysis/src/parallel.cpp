#include "biodyn/analysis/parallel.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

#include "biodyn/error.hpp"
#include "biodyn/analysis/report.hpp"

namespace biodyn::studies {

int threads_option(const StudyArgs& args, const std::string& study) {
  const double threads = option(args, "threads", 0);
  if (!(threads >= 0 && threads <= 1024) || threads != std::floor(threads))
    throw Error(study + ": threads must be a whole number from 0 (every core) to 1024 (got " + number(threads) + ")");
  return static_cast<int>(threads);
}

int threads_used(int threads, size_t n) {
  const int cores = std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  return static_cast<int>(std::max<size_t>(1, std::min<size_t>(n, threads > 0 ? threads : cores)));
}

void parallel_for(size_t n, int threads, const std::function<void(size_t k)>& task,
                  const std::function<void(size_t k, size_t finished)>& done) {
  std::vector<std::exception_ptr> errors(n);
  std::atomic<size_t> next{0};
  std::mutex mutex;
  size_t finished = 0;
  const auto work = [&] {
    for (size_t k; (k = next++) < n;) {
      try {
        task(k);
      } catch (...) {
        errors[k] = std::current_exception();
      }
      const std::lock_guard<std::mutex> lock(mutex);
      ++finished;
      if (done && !errors[k]) done(k, finished);
    }
  };
  const int count = threads_used(threads, n);
  std::vector<std::thread> pool;
  for (int i = 1; i < count; ++i) pool.emplace_back(work);
  work();  // this thread is one of them
  for (auto& t : pool) t.join();
  for (const auto& e : errors)
    if (e) std::rethrow_exception(e);
}

}  // namespace biodyn::studies
