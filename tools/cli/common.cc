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
  // a terminal gets a redrawn bar; a log file gets a line per tenth of the work
  static thread_local int last_tenth = -1;
  const bool tty = ::isatty(2);
  if (!tty) {
    const int tenth = total > 0 ? 10 * done / total : 10;
    if (tenth == last_tenth && done < total) return;
    last_tenth = done >= total ? -1 : tenth;
  }
  const int width = 30;
  const int filled = total > 0 ? width * done / total : width;
  const double rate = elapsed_s > 0 ? done / elapsed_s : 0.0;
  const double eta = rate > 0 ? (total - done) / rate : 0.0;
  std::string bar(static_cast<size_t>(filled), '#');
  bar.append(static_cast<size_t>(width - filled), '.');
  std::fprintf(stderr, "%s%s [%s] %d/%d  %.1f/s  ETA %.0fs %s", tty ? "\r" : "", label.c_str(), bar.c_str(), done, total,
               rate, eta, tty && done < total ? "" : "\n");
  std::fflush(stderr);
}

}  // namespace mechsearch::cli
