#include "mechsearch/base/worker_pool.h"

#include <algorithm>
#include <chrono>
#include <exception>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <vector>

namespace mechsearch {

int HardwareWorkers() {
  return static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
}

bool WorkItems::Next(int& item) {
  if (stopped_) return false;
  const int i = next_++;
  if (i >= count_) return false;
  item = i;
  return true;
}

int RunWorkerPool(int count, const WorkerPoolOptions& options,
                  const std::function<void(int, WorkItems&)>& worker) {
  WorkItems items(std::max(0, count));
  if (items.count() == 0) {
    if (options.progress) options.progress(0, 0);
    return 0;
  }
  std::exception_ptr first_error;
  std::mutex error_mutex;
  auto keep = [&](std::exception_ptr e) {
    std::lock_guard<std::mutex> lock(error_mutex);
    if (!first_error) first_error = e;
    items.Stop();
  };
  std::atomic<int> running{0};
  // each thread: the caller's worker, any exception kept (the first) and the batch stopped
  auto run = [&](int w) {
    try {
      worker(w, items);
    } catch (...) {
      keep(std::current_exception());
    }
    --running;
  };
  // no more workers than items
  const int workers = std::clamp(options.workers, 1, items.count());
  std::vector<std::thread> threads;
  threads.reserve(static_cast<size_t>(workers));
  try {
    if (options.progress) options.progress(0, items.count());
    for (int w = 0; w < workers; ++w) {
      ++running;
      try {
        threads.emplace_back(run, w);
      } catch (...) {
        --running;
        throw;
      }
    }
    // progress from this thread while any worker runs; cancel stops the batch
    const auto period = std::chrono::duration<double>(std::max(0.001, options.progress_period_s));
    while (running.load() > 0) {
      if (options.cancel && options.cancel->load()) items.Stop();
      // sleep a period, waking early when the workers are done
      const auto until = std::chrono::steady_clock::now() + period;
      while (running.load() > 0 && std::chrono::steady_clock::now() < until)
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
      if (running.load() > 0 && options.progress) options.progress(items.finished(), items.count());
    }
  } catch (...) {
    // a thread that did not start or a progress callback that threw: stop, wait, report
    keep(std::current_exception());
  }
  for (std::thread& t : threads) t.join();
  if (first_error) {
    try {
      std::rethrow_exception(first_error);
    } catch (const std::exception&) {
      throw;
    } catch (...) {
      throw std::runtime_error("a worker stopped on an exception that is not a std::exception");
    }
  }
  if (options.progress && items.finished() == items.count())
    options.progress(items.finished(), items.count());
  return items.finished();
}

}  // namespace mechsearch
