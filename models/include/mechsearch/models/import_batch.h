// A batch of mesh imports into one object set (`mechsearch objects import`): each (file,
// size) job in its own child process (isolated_import.h), on a pool of workers, the set's
// index rewritten atomically after every object, one writer for the set for the whole batch.
#pragma once

#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "mechsearch/models/isolated_import.h"
#include "mechsearch/models/mesh_import.h"

namespace mechsearch {

// one object of a batch: a mesh file at one size. Copyable, movable.
struct ImportJob {
  std::filesystem::path file;
  double fit_longest = 0.0;  // m, the longest side; 0: as the options scale it
  std::string name_suffix;   // appended to the object's name ("_v1" for a variant)
};

struct ImportBatchConfig {
  std::vector<ImportJob> jobs;
  ImportOptions options;  // each job's fit_longest and name_suffix replace these
  ImportIsolation isolation;
  std::map<std::string, std::string> faults;  // file -> ImportIsolation::fault, for tests
  std::filesystem::path out;                  // the object set's folder
  int workers = 1;
  // each job's report, in the order they finish, one at a time (from a worker thread)
  std::function<void(const ImportJob&, const ImportReport&)> on_report;
};

struct ImportBatchResult {
  int imported = 0;  // jobs imported and written to the index (a later one of the same name
                     // replaces an earlier one)
  int failed = 0;    // jobs that failed (and jobs not run after a stop)
  // why the batch stopped early (the index could not be written, e.g. a full disk); empty
  // when every job ran. The set keeps what its index lists: the same batch again imports
  // the rest
  std::string stopped;
  double wall_s = 0;
};

// runs the batch; throws std::runtime_error when the set is locked by another writer or its
// folder cannot be opened. A failed file is counted and reported, never thrown. (The stop
// and the lock are tested through the CLI: tests/tools/writers_test.cc.)
ImportBatchResult RunImportBatch(const ImportBatchConfig& config);

}  // namespace mechsearch
