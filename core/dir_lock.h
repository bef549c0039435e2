// An advisory lock on a folder (issue 21, concurrency): DIR/.lock held with flock(2) for as long
// as the object lives, with the holder's pid written into it. A second fdbench process that asks
// for the same folder fails at once with an error naming the holder's pid; a lock left by a
// killed process is no obstacle (the kernel drops flock locks with their process; the next
// holder takes the file over and writes its own pid).
#pragma once

#include <string>

namespace fdb::core {

class DirLock {
 public:
  // Creates dir if missing. Throws fdb::Error naming the folder, `what` (e.g. "dataset folder",
  // "run folder") and the holder's pid when another process holds it.
  DirLock(const std::string& dir, const std::string& what);
  ~DirLock();
  DirLock(const DirLock&) = delete;
  DirLock& operator=(const DirLock&) = delete;
  // releases the lock into a plain fd the caller now owns (-1 if released already)
  int Release();

 private:
  int fd_ = -1;
};

// The lock as a bare file descriptor (for classes that keep an int): the same checks as DirLock.
int AcquireDirLock(const std::string& dir, const std::string& what);

}  // namespace fdb::core
