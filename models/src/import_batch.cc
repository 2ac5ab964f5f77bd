#include "mechsearch/models/import_batch.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <mutex>

#include "mechsearch/base/folder_lock.h"
#include "mechsearch/base/worker_pool.h"
#include "mechsearch/models/object_set.h"

namespace mechsearch {

ImportBatchResult RunImportBatch(const ImportBatchConfig& config) {
  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  // one writer for the object set, for the whole batch
  const FolderLock writer = FolderLock::Acquire(config.out, "objects import");
  // what a killed batch left in the temporary folder
  RemoveStaleImportFolders();
  // the index lists every object already in the folder; it is rewritten after each import
  std::vector<ObjectSummary> index;
  if (std::filesystem::exists(config.out / "objects.json"))
    index = ObjectSet::Open(config.out).summaries();
  ImportBatchResult result;
  std::mutex mutex;
  std::atomic<bool> stop{false};
  // each worker imports whole files, one child process each
  auto work = [&](int item) {
    if (stop) return;
    const ImportJob& job = config.jobs[static_cast<size_t>(item)];
    ImportIsolation isolation = config.isolation;
    if (auto it = config.faults.find(job.file.string()); it != config.faults.end())
      isolation.fault = it->second;
    ImportOptions options = config.options;
    options.fit_longest = job.fit_longest;
    options.name_suffix = job.name_suffix;
    ObjectSummary summary;
    ImportReport report = ImportMeshIsolated(job.file, options, isolation, config.out, summary);
    std::lock_guard<std::mutex> lock(mutex);
    // the index with this object, replacing one of the same name
    if (report.ok) {
      try {
        std::vector<ObjectSummary> updated = index;
        std::erase_if(updated, [&](const ObjectSummary& s) { return s.name == summary.name; });
        updated.push_back(summary);
        WriteIndex(config.out, updated);
        index = std::move(updated);
        ++result.imported;
      } catch (const std::exception& e) {
        report.ok = false;
        report.error = std::string("cannot update the index: ") + e.what();
        if (result.stopped.empty()) result.stopped = e.what();
        stop = true;
      }
    }
    if (config.on_report) config.on_report(job, report);
  };
  WorkerPoolOptions pool;
  pool.workers = std::min<int>(config.workers, static_cast<int>(config.jobs.size()));
  pool.cancel = &stop;
  ParallelFor(static_cast<int>(config.jobs.size()), pool, work);
  result.failed = static_cast<int>(config.jobs.size()) - result.imported;
  result.wall_s = std::chrono::duration<double>(Clock::now() - start).count();
  return result;
}

}  // namespace mechsearch
