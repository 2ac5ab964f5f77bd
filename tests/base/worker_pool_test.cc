// The worker pool: every item once, per-worker state, errors of any type on the caller,
// a stopped batch takes no new item, progress, cancel.
#include "mechsearch/base/worker_pool.h"

#include <gtest/gtest.h>

#include <mutex>
#include <set>
#include <stdexcept>
#include <thread>
#include <vector>

namespace mechsearch {
namespace {

TEST(WorkerPoolTest, EveryItemRunsOnceForAnyWorkerCount) {
  for (int workers : {0, 1, 2, 7}) {
    std::vector<int> runs(100, 0);
    WorkerPoolOptions o;
    o.workers = workers;
    const int finished = ParallelFor(100, o, [&](int i) { ++runs[static_cast<size_t>(i)]; });
    EXPECT_EQ(finished, 100) << workers << " workers";
    for (int r : runs) ASSERT_EQ(r, 1) << workers << " workers";
  }
}

TEST(WorkerPoolTest, EachWorkerBuildsItsStateOnceOnItsOwnThread) {
  std::mutex m;
  std::set<int> made;
  std::set<std::thread::id> threads;
  std::vector<int> owner(50, -1);
  WorkerPoolOptions o;
  o.workers = 3;
  ParallelFor(
      50, o,
      [&](int w) {
        std::lock_guard<std::mutex> lock(m);
        EXPECT_TRUE(made.insert(w).second) << "worker " << w << " built its state twice";
        EXPECT_NE(std::this_thread::get_id(), std::thread::id());
        threads.insert(std::this_thread::get_id());
        return w;
      },
      [&](int& state, int i) { owner[static_cast<size_t>(i)] = state; });
  EXPECT_EQ(made, (std::set<int>{0, 1, 2}));
  EXPECT_EQ(threads.size(), 3u);
  EXPECT_FALSE(threads.count(std::this_thread::get_id())) << "ran on the calling thread";
  for (int w : owner) EXPECT_TRUE(w >= 0 && w < 3);
}

TEST(WorkerPoolTest, ASetupErrorOfAnyTypeReachesTheCaller) {
  WorkerPoolOptions o;
  o.workers = 2;
  int items = 0;
  // a std::exception keeps its type and message
  try {
    ParallelFor(
        10, o,
        [](int w) -> int {
          if (w == 1) throw std::invalid_argument("no GL context on worker 1");
          return 0;
        },
        [&](int&, int) {});
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "no GL context on worker 1");
  }
  // anything else becomes a runtime_error, not std::terminate
  EXPECT_THROW(ParallelFor(
                   10, o, [](int) -> int { throw 42; }, [&](int&, int) { ++items; }),
               std::runtime_error);
  EXPECT_EQ(items, 0);
}

TEST(WorkerPoolTest, AnItemsExceptionStopsTheBatch) {
  // one worker: items 0-3 run, item 3 throws, nothing after it is taken
  int ran = 0;
  WorkerPoolOptions one;
  EXPECT_THROW(ParallelFor(1000, one,
                           [&](int i) {
                             ++ran;
                             if (i == 3) throw std::logic_error("item 3");
                           }),
               std::logic_error);
  EXPECT_EQ(ran, 4);
  // two workers: the other finishes what it holds and takes no more
  std::atomic<int> ran2{0};
  WorkerPoolOptions two;
  two.workers = 2;
  EXPECT_THROW(ParallelFor(100000, two,
                           [&](int i) {
                             ++ran2;
                             if (i == 3) throw std::logic_error("item 3");
                           }),
               std::logic_error);
  EXPECT_LT(ran2.load(), 100000);
}

TEST(WorkerPoolTest, AProgressCallbackThatThrowsStopsTheBatchAndReachesTheCaller) {
  WorkerPoolOptions o;
  o.workers = 2;
  o.progress_period_s = 0.001;
  o.progress = [](int done, int) {
    if (done > 0) throw std::runtime_error("disk full");
  };
  EXPECT_THROW(ParallelFor(100000, o,
                           [](int) { std::this_thread::sleep_for(std::chrono::microseconds(50)); }),
               std::runtime_error);
}

TEST(WorkerPoolTest, NoMoreWorkersThanItemsAndNoneForAnEmptyBatch) {
  std::atomic<int> states{0};
  WorkerPoolOptions o;
  o.workers = 8;
  ParallelFor(
      3, o, [&](int) { return ++states; }, [](int&, int) {});
  EXPECT_EQ(states.load(), 3);
  states = 0;
  EXPECT_EQ(ParallelFor(
                0, o, [&](int) { return ++states; }, [](int&, int) {}),
            0);
  EXPECT_EQ(states.load(), 0);
}

TEST(WorkerPoolTest, ProgressEndsAtTheCountAndNeverGoesBack) {
  std::vector<std::pair<int, int>> calls;
  WorkerPoolOptions o;
  o.workers = 2;
  o.progress_period_s = 0.002;
  o.progress = [&](int done, int total) { calls.emplace_back(done, total); };
  ParallelFor(40, o, [](int) { std::this_thread::sleep_for(std::chrono::milliseconds(2)); });
  // at the start and at the end at least
  ASSERT_GE(calls.size(), 2u);
  EXPECT_EQ(calls.front(), std::make_pair(0, 40));
  EXPECT_EQ(calls.back(), std::make_pair(40, 40));
  for (size_t k = 1; k < calls.size(); ++k) {
    EXPECT_GE(calls[k].first, calls[k - 1].first);
    EXPECT_EQ(calls[k].second, 40);
  }
}

TEST(WorkerPoolTest, CancelStopsTakingItemsAndReturnsWhatFinished) {
  std::atomic<bool> cancel{false};
  std::atomic<int> ran{0};
  WorkerPoolOptions o;
  o.workers = 2;
  o.progress_period_s = 0.001;
  o.cancel = &cancel;
  const int finished = ParallelFor(100000, o, [&](int) {
    if (++ran == 20) cancel = true;
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  });
  EXPECT_GE(finished, 20);
  EXPECT_LT(finished, 100000);
  EXPECT_EQ(finished, ran.load());
}

TEST(WorkerPoolTest, AnEmptyBatchRunsNothing) {
  int ran = 0;
  EXPECT_EQ(ParallelFor(0, WorkerPoolOptions{}, [&](int) { ++ran; }), 0);
  EXPECT_EQ(ran, 0);
}

}  // namespace
}  // namespace mechsearch
