// Small file helpers shared by every module: atomic writes and whole-file reads.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

namespace mechsearch {

// writes to PATH.tmp.PID.THREAD then renames over PATH, so readers never see a torn file
// and concurrent writers of one path each leave a whole one.
// throws std::runtime_error naming the file and the reason (e.g. disk full).
void WriteFileAtomic(const std::filesystem::path& path, std::string_view bytes);

// the largest file mechsearch reads whole unless a caller says otherwise (4 GiB)
inline constexpr uintmax_t kMaxReadBytes = uintmax_t{4} << 30;

// reads a whole regular file of at most max_bytes; throws std::runtime_error naming the file
// and the reason when it cannot: missing, unreadable, not a regular file (a FIFO, a device, a
// directory, a symlink to one of those: refused without blocking), or over the cap.
std::string ReadFile(const std::filesystem::path& path, uintmax_t max_bytes = kMaxReadBytes);

// the same checks without reading, for a file another library opens (assimp, OpenCV):
// throws std::runtime_error naming the file and the reason; returns its size
uintmax_t RequireRegularFile(const std::filesystem::path& path,
                             uintmax_t max_bytes = kMaxReadBytes);

// true for a relative path that stays inside the folder it is joined to: not empty, not
// absolute, no "." or ".." or empty component, no backslash or control character. File
// names read from our own index files must pass it before they are opened or written.
bool IsContainedRelativePath(std::string_view path);

// the time now in UTC, "2026-12-20T18:00:00Z": the stamps written into run and lock files
std::string UtcNow();

// 64-bit FNV-1a of bytes, continuing from h (chain calls to hash several pieces): the same
// value on every platform, for content keys and seeds derived from names
inline constexpr uint64_t kFnvOffset = 0xcbf29ce484222325ull;
// the start ContentHash, trial seeds and the dataset's hashes have always used: FNV's offset
// basis with its last decimal digit missing. Kept, because changing it would change every
// cache key and every trial seed.
inline constexpr uint64_t kFnvOffsetOfRecords = 1469598103934665603ull;
constexpr uint64_t Fnv1a(std::string_view bytes, uint64_t h = kFnvOffset) {
  for (const char c : bytes) h = (h ^ static_cast<unsigned char>(c)) * 0x100000001b3ull;
  return h;
}

// 64-bit FNV-1a hash, as 16 hex digits: content keys for caches.
std::string ContentHash(std::string_view bytes);

}  // namespace mechsearch
