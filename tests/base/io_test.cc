// Whole-file reads take only regular files, up to a cap, and say which file and why.
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "mechsearch/base/io.h"

namespace mechsearch {
namespace {

namespace fs = std::filesystem;

std::string ErrorOf(const fs::path& p, uintmax_t cap = kMaxReadBytes) {
  try {
    ReadFile(p, cap);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

TEST(ReadFile, ReadsARegularFileAndRefusesEverythingElseByName) {
  const fs::path dir = fs::temp_directory_path() / ("io_test_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  WriteFileAtomic(dir / "a.txt", "hello\n");
  EXPECT_EQ(ReadFile(dir / "a.txt"), "hello\n");
  EXPECT_EQ(RequireRegularFile(dir / "a.txt"), 6u);
  // a FIFO (no writer: a plain open would block), a device, a directory, a missing file
  ASSERT_EQ(::mkfifo((dir / "fifo").c_str(), 0644), 0);
  fs::create_symlink("/dev/zero", dir / "zero");
  EXPECT_EQ(ErrorOf(dir / "fifo"), (dir / "fifo").string() + ": not a regular file (a FIFO)");
  EXPECT_EQ(ErrorOf(dir / "zero"),
            (dir / "zero").string() + ": not a regular file (a character device)");
  EXPECT_EQ(ErrorOf(dir), dir.string() + ": not a regular file (a directory)");
  EXPECT_NE(ErrorOf(dir / "missing").find("cannot open: No such file"), std::string::npos);
  EXPECT_THROW(RequireRegularFile(dir / "fifo"), std::runtime_error);
  // over the cap
  EXPECT_EQ(ErrorOf(dir / "a.txt", 5), (dir / "a.txt").string() + ": 6 bytes, over the limit of 5");
  // a file under /proc reports no size and is read to its end
  EXPECT_NE(ReadFile("/proc/self/status").find("Pid:"), std::string::npos);
  fs::remove_all(dir);
}

TEST(Fnv1a, IsTheStandardHashAndTheRecordsKeepTheirOwnStart) {
  // FNV-1a's published value for "a"
  EXPECT_EQ(Fnv1a("a"), 0xaf63dc4c8601ec8cull);
  // content keys (and trial seeds) start from the offset they have always used: a cache made
  // before stays valid, a trial keeps its seed
  EXPECT_EQ(ContentHash("a"), "44bd8ad473cd9906");
  EXPECT_EQ(Fnv1a("bc", Fnv1a("a")), Fnv1a("abc"));  // pieces chain
}

}  // namespace
}  // namespace mechsearch
