#include "mechsearch/base/io.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <stdexcept>
#include <thread>

namespace mechsearch {

void WriteFileAtomic(const std::filesystem::path& path, std::string_view bytes) {
  // write a sibling temp file, flush it to disk, then rename over the target
  // the temp name is unique to this process and thread, so concurrent writers never share it
  std::filesystem::path tmp = path;
  tmp += ".tmp." + std::to_string(::getpid()) + "." +
         std::to_string(std::hash<std::thread::id>{}(std::this_thread::get_id()));
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (!f) {
    throw std::runtime_error(path.string() + ": cannot write: " + std::strerror(errno));
  }
  bool ok = std::fwrite(bytes.data(), 1, bytes.size(), f) == bytes.size();
  ok = (std::fflush(f) == 0) && ok;
  int err = errno;
  ok = (::fsync(::fileno(f)) == 0 || errno == EINVAL) && ok;
  ok = (std::fclose(f) == 0) && ok;
  if (!ok) {
    std::filesystem::remove(tmp);
    throw std::runtime_error(path.string() + ": write failed: " + std::strerror(err ? err : errno));
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::filesystem::remove(tmp);
    throw std::runtime_error(path.string() + ": cannot rename into place: " + ec.message());
  }
}

namespace {

// what a file that is not a regular one is, for the message
const char* KindOf(mode_t mode) {
  if (S_ISDIR(mode)) return "a directory";
  if (S_ISFIFO(mode)) return "a FIFO";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISSOCK(mode)) return "a socket";
  return "not a regular file";
}

// opens a regular file of at most max_bytes for reading (never blocking on a FIFO); throws
// naming it. The caller closes the descriptor.
int OpenRegularFile(const std::filesystem::path& path, uintmax_t max_bytes, uintmax_t& size) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) throw std::runtime_error(path.string() + ": cannot open: " + std::strerror(errno));
  struct stat st {};
  if (::fstat(fd, &st) != 0) {
    const int err = errno;
    ::close(fd);
    throw std::runtime_error(path.string() + ": cannot stat: " + std::strerror(err));
  }
  if (!S_ISREG(st.st_mode)) {
    ::close(fd);
    throw std::runtime_error(path.string() + ": not a regular file (" + KindOf(st.st_mode) + ")");
  }
  size = static_cast<uintmax_t>(st.st_size);
  if (size > max_bytes) {
    ::close(fd);
    throw std::runtime_error(path.string() + ": " + std::to_string(size) +
                             " bytes, over the limit of " + std::to_string(max_bytes));
  }
  return fd;
}

}  // namespace

std::string ReadFile(const std::filesystem::path& path, uintmax_t max_bytes) {
  uintmax_t size = 0;
  const int fd = OpenRegularFile(path, max_bytes, size);
  // read to the end: files under /proc report no size, a growing file stops at the cap
  std::string bytes;
  bytes.reserve(static_cast<size_t>(size));
  char buf[1 << 16];
  for (;;) {
    const ssize_t n = ::read(fd, buf, sizeof(buf));
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      const int err = errno;
      ::close(fd);
      throw std::runtime_error(path.string() + ": read failed: " + std::strerror(err));
    }
    if (n == 0) break;
    bytes.append(buf, static_cast<size_t>(n));
    if (bytes.size() > max_bytes) {
      ::close(fd);
      throw std::runtime_error(path.string() + ": over the limit of " + std::to_string(max_bytes) +
                               " bytes");
    }
  }
  ::close(fd);
  return bytes;
}

uintmax_t RequireRegularFile(const std::filesystem::path& path, uintmax_t max_bytes) {
  uintmax_t size = 0;
  ::close(OpenRegularFile(path, max_bytes, size));
  return size;
}

bool IsContainedRelativePath(std::string_view path) {
  if (path.empty() || path.front() == '/') return false;
  size_t start = 0;
  while (start <= path.size()) {
    size_t end = path.find('/', start);
    if (end == std::string_view::npos) end = path.size();
    const std::string_view part = path.substr(start, end - start);
    if (part.empty() || part == "." || part == "..") return false;
    for (char c : part) {
      if (static_cast<unsigned char>(c) < 32 || c == '\\') return false;
    }
    start = end + 1;
  }
  return true;
}

std::string UtcNow() {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&now, &tm);
  char buf[32];
  std::strftime(buf, sizeof(buf), "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

std::string ContentHash(std::string_view bytes) {
  const uint64_t h = Fnv1a(bytes, kFnvOffsetOfRecords);
  char buf[17];
  std::snprintf(buf, sizeof(buf), "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

}  // namespace mechsearch
