// One writer per folder: an advisory lock (flock) on FOLDER/.writer.lock, held for a whole
// command. The file names its holder (pid, host, start time) for the message a second writer
// gets, and is removed when the lock is released. The kernel drops the lock when the holder
// exits or is killed, so a lock whose holder is gone (its file left behind) is simply taken by
// the next writer.
//
// On NFS, Linux maps flock to the NFS byte-range locks, so writers on different Slurm nodes
// exclude each other where the mount supports locking (NFSv4, or NFSv3 with lockd). Where the
// file system has no locks at all (ENOLCK, EOPNOTSUPP: e.g. Lustre mounted without `flock`),
// the lock is refused with a message saying so; MECHSEARCH_NO_LOCK=1 then runs unlocked, and
// one writer per folder is the user's to keep. On NFS the emulated lock belongs to the
// process, so two locks of one folder within one process do not exclude each other there;
// mechsearch takes one lock per folder per command.
#pragma once

#include <filesystem>
#include <string>

namespace mechsearch {

// Move-only RAII owner of a folder's writer lock.
class FolderLock {
 public:
  // takes the lock of `folder` (made if missing) for `command` (e.g. "study run"), or
  // throws std::runtime_error naming the folder and the holder (pid, host, since when), or
  // why the folder cannot be made or locked
  static FolderLock Acquire(const std::filesystem::path& folder, const std::string& command);

  FolderLock(FolderLock&& other) noexcept;
  FolderLock& operator=(FolderLock&& other) noexcept;
  FolderLock(const FolderLock&) = delete;
  FolderLock& operator=(const FolderLock&) = delete;
  ~FolderLock();

  // the lock file, FOLDER/.writer.lock
  const std::filesystem::path& file() const { return file_; }

 private:
  FolderLock(std::filesystem::path file, int fd) : file_(std::move(file)), fd_(fd) {}
  void Release() noexcept;
  std::filesystem::path file_;
  int fd_ = -1;
};

// the lock file's name inside a locked folder
inline constexpr const char* kFolderLockName = ".writer.lock";

}  // namespace mechsearch
