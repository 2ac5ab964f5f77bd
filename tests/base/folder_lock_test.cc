// One writer per folder: the lock is exclusive across processes and within one, names its
// holder to the writer it turns away, is taken over when its holder is killed, and moves.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "mechsearch/base/folder_lock.h"

namespace mechsearch {
namespace {

namespace fs = std::filesystem;

fs::path Scratch(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / (name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  return dir;
}

// the message of the Acquire that fails, "" when it succeeds
std::string RefusalOf(const fs::path& dir) {
  try {
    FolderLock lock = FolderLock::Acquire(dir, "test");
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

TEST(FolderLock, ASecondWriterIsRefusedUntilTheFirstLetsGo) {
  const fs::path dir = Scratch("folder_lock_same");
  {
    const FolderLock first = FolderLock::Acquire(dir, "study run");
    const std::string why = RefusalOf(dir);
    EXPECT_NE(why.find(dir.string() + ": another writer holds it (study run, pid " +
                       std::to_string(::getpid()) + " on "),
              std::string::npos)
        << why;
    EXPECT_NE(why.find(" since 20"), std::string::npos) << why;
  }
  // released with its owner, its file removed
  EXPECT_FALSE(fs::exists(dir / kFolderLockName));
  EXPECT_EQ(RefusalOf(dir), "");
}

TEST(FolderLock, MovingTheOwnerMovesTheLock) {
  const fs::path dir = Scratch("folder_lock_move");
  FolderLock a = FolderLock::Acquire(dir, "a");
  FolderLock b = std::move(a);
  EXPECT_NE(RefusalOf(dir), "");
  b = FolderLock::Acquire(Scratch("folder_lock_move_other"), "b");  // releases the first
  EXPECT_EQ(RefusalOf(dir), "");
}

TEST(FolderLock, AnotherProcessHoldsItAndALockWhoseHolderIsKilledIsTakenOver) {
  const fs::path dir = Scratch("folder_lock_process");
  int ready[2];
  ASSERT_EQ(::pipe(ready), 0);
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    // the holder: takes the lock, says so, and waits to be killed
    try {
      FolderLock lock = FolderLock::Acquire(dir, "holder");
      const char c = 'x';
      if (::write(ready[1], &c, 1) != 1) ::_exit(2);
      for (;;) ::pause();
    } catch (...) {
      ::_exit(1);
    }
  }
  ::close(ready[1]);  // a holder that fails closes the pipe: the read returns, not hangs
  char c = 0;
  ASSERT_EQ(::read(ready[0], &c, 1), 1);
  const std::string why = RefusalOf(dir);
  EXPECT_NE(why.find("holder, pid " + std::to_string(child)), std::string::npos) << why;
  // the holder dies without a word: the kernel drops its lock, the next writer takes it
  ::kill(child, SIGKILL);
  int status = 0;
  ::waitpid(child, &status, 0);
  EXPECT_TRUE(fs::exists(dir / kFolderLockName));  // left behind, naming the dead holder
  EXPECT_EQ(RefusalOf(dir), "");
  ::close(ready[0]);
}

}  // namespace
}  // namespace mechsearch
