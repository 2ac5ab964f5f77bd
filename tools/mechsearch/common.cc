#include <unistd.h>

#include <cstdio>
#include <thread>

#include "commands.h"
#include "mechsearch/models/procedural.h"

namespace mechsearch::cli {

ObjectSet OpenObjectSet(const std::string& dir) {
  if (!dir.empty()) return ObjectSet::Open(dir);
  return ObjectSet::Open(BuiltinObjectSetDir());
}

int ResolveJobs(int jobs) {
  return jobs > 0 ? jobs : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
}

void PrintProgress(const std::string& label, int done, int total, double elapsed_s) {
  const int width = 30;
  const int filled = total > 0 ? width * done / total : width;
  const double rate = elapsed_s > 0 ? done / elapsed_s : 0.0;
  const double eta = rate > 0 ? (total - done) / rate : 0.0;
  std::string bar(static_cast<size_t>(filled), '#');
  bar.append(static_cast<size_t>(width - filled), '.');
  std::fprintf(stderr, "\r%s [%s] %d/%d  %.1f/s  ETA %.0fs ", label.c_str(), bar.c_str(), done, total, rate, eta);
  if (done >= total) std::fprintf(stderr, "\n");
  std::fflush(stderr);
}

}  // namespace mechsearch::cli
