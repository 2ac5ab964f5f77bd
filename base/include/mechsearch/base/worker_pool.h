// The one worker pool: every parallel loop of the project runs its items through it, and
// no other code starts a thread.
//
// A batch is `count` independent items. Each worker first builds its own state (a renderer
// with its GL context, a heap generator, planners), then takes items in turn from a shared
// counter, so which worker runs an item never matters to a result written to the item's
// own slot. The calling thread reports progress while the workers run.
//
// Errors: an exception of any type thrown by a worker's setup or escaping an item stops the
// batch. No worker takes a new item, and RunWorkerPool rethrows the first one on the calling thread
// once every worker has stopped (a std::exception as itself, anything else as a
// std::runtime_error). A failure that the batch should count and go on from (a heap that
// did not settle, a mesh that did not import) is the item's to catch and record.
#pragma once

#include <atomic>
#include <functional>

namespace mechsearch {

struct WorkerPoolOptions {
  int workers = 1;  // threads; below 1 runs one, and never more than there are items
  // called on the calling thread with (items finished, count): before any worker starts,
  // every progress_period_s while the workers run, and once at the end of a batch that
  // completed. If it throws, the batch stops and the exception reaches the caller
  std::function<void(int, int)> progress;
  double progress_period_s = 0.25;
  // set by anyone (a signal handler, another thread) to stop taking items; Run returns
  // normally with the items finished so far
  const std::atomic<bool>* cancel = nullptr;
};

// the machine's hardware threads, at least 1: the default worker count
int HardwareWorkers();

// hands out the items of a batch; shared by the workers
class WorkItems {
 public:
  explicit WorkItems(int count) : count_(count) {}
  // the next item into `item`; false when there is none left or the batch has stopped
  bool Next(int& item);
  // one item finished
  void Finished() { ++finished_; }
  int finished() const { return finished_.load(); }
  int count() const { return count_; }
  void Stop() { stopped_ = true; }
  bool stopped() const { return stopped_.load(); }

 private:
  const int count_;
  std::atomic<int> next_{0}, finished_{0};
  std::atomic<bool> stopped_{false};
};

// runs `worker(index, items)` on each of options.workers threads (index 0, 1, ...) and
// waits for all of them. Returns the items finished (count unless cancelled). Throws as
// the header says. An empty batch starts no worker (and builds no state).
int RunWorkerPool(int count, const WorkerPoolOptions& options,
                  const std::function<void(int, WorkItems&)>& worker);

// the usual shape: state = make_state(worker index) once per worker, then
// body(state, item) for each item it takes
template <class MakeState, class Body>
int ParallelFor(int count, const WorkerPoolOptions& options, MakeState&& make_state, Body&& body) {
  return RunWorkerPool(count, options, [&](int w, WorkItems& items) {
    auto state = make_state(w);
    for (int i = 0; items.Next(i);) {
      body(state, i);
      items.Finished();
    }
  });
}

// the same without per-worker state
template <class Body>
int ParallelFor(int count, const WorkerPoolOptions& options, Body&& body) {
  return ParallelFor(
      count, options, [](int) { return 0; }, [&](int&, int i) { body(i); });
}

}  // namespace mechsearch
