#include "mechsearch/base/folder_lock.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <string>
#include <utility>

#include "mechsearch/base/io.h"

namespace mechsearch {
namespace {

std::string HostName() {
  char host[256] = {};
  if (::gethostname(host, sizeof(host) - 1) != 0) return "unknown host";
  return host;
}

// the holder's line in the lock file, "" when it cannot be read
std::string HolderOf(int fd) {
  char buf[512] = {};
  const ssize_t n = ::pread(fd, buf, sizeof(buf) - 1, 0);
  if (n <= 0) return "";
  std::string line(buf, static_cast<size_t>(n));
  while (!line.empty() && (line.back() == '\n' || line.back() == ' ')) line.pop_back();
  return line;
}

}  // namespace

FolderLock FolderLock::Acquire(const std::filesystem::path& folder, const std::string& command) {
  std::error_code ec;
  std::filesystem::create_directories(folder, ec);
  if (ec) throw std::runtime_error(folder.string() + ": cannot create folder: " + ec.message());
  const std::filesystem::path file = std::filesystem::absolute(folder) / kFolderLockName;
  // a released lock's file is removed: retry when the one locked was unlinked meanwhile
  for (int attempt = 0;; ++attempt) {
    const int fd = ::open(file.c_str(), O_RDWR | O_CREAT | O_CLOEXEC | O_NOFOLLOW, 0644);
    if (fd < 0)
      throw std::runtime_error(folder.string() + ": cannot open its writer lock " + file.string() +
                               ": " + std::strerror(errno));
    if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
      const int err = errno;
      const std::string holder = HolderOf(fd);
      ::close(fd);
      if (err == EWOULDBLOCK)
        throw std::runtime_error(folder.string() + ": another writer holds it (" +
                                 (holder.empty() ? std::string("holder unknown") : holder) +
                                 "); wait for it to finish, or choose another folder");
      // a file system without locks: refused unless the user takes one writer on themselves
      const char* no_lock = std::getenv("MECHSEARCH_NO_LOCK");
      if (no_lock && std::string(no_lock) == "1") return FolderLock(file, -1);
      throw std::runtime_error(folder.string() + ": its file system cannot lock " + file.string() +
                               " (" + std::strerror(err) +
                               "); set MECHSEARCH_NO_LOCK=1 to run unlocked, keeping one "
                               "writer per folder yourself");
    }
    struct stat locked {
    }, named{};
    if (::fstat(fd, &locked) == 0 && ::stat(file.c_str(), &named) == 0 &&
        locked.st_ino == named.st_ino && locked.st_dev == named.st_dev) {
      // the holder, for the message of the next writer that finds it taken
      const std::string line = command + ", pid " + std::to_string(::getpid()) + " on " +
                               HostName() + " since " + UtcNow() + "\n";
      if (::ftruncate(fd, 0) == 0) {
        const ssize_t written = ::pwrite(fd, line.data(), line.size(), 0);
        (void)written;  // the lock holds without its description
      }
      return FolderLock(file, fd);
    }
    ::close(fd);
    if (attempt > 100)
      throw std::runtime_error(folder.string() + ": its writer lock keeps being replaced");
  }
}

FolderLock::FolderLock(FolderLock&& other) noexcept
    : file_(std::move(other.file_)), fd_(std::exchange(other.fd_, -1)) {}

FolderLock& FolderLock::operator=(FolderLock&& other) noexcept {
  if (this != &other) {
    Release();
    file_ = std::move(other.file_);
    fd_ = std::exchange(other.fd_, -1);
  }
  return *this;
}

FolderLock::~FolderLock() {
  // the file goes while the lock is still held (a writer that opened it meanwhile sees it
  // unlinked and opens a new one), then closing releases the lock
  Release();
}

void FolderLock::Release() noexcept {
  if (fd_ < 0) return;
  // only the file this lock holds: never one that replaced it meanwhile
  struct stat held {
  }, named{};
  if (::fstat(fd_, &held) == 0 && ::stat(file_.c_str(), &named) == 0 &&
      held.st_ino == named.st_ino && held.st_dev == named.st_dev)
    ::unlink(file_.c_str());
  ::close(std::exchange(fd_, -1));
}

}  // namespace mechsearch
