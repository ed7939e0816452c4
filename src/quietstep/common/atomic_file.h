#pragma once
// An output file that appears whole or not at all: written to `<path>.tmp`, renamed onto `path` by
// commit() once every byte is out. A write error (a full disk, a file-size limit) or a file never
// committed (an exception on the way) leaves no file at `path` and no `.tmp` behind.
#include <fstream>
#include <string>

namespace quietstep {

class AtomicFile {
 public:
  // Throws std::runtime_error naming `path` (and `what`, e.g. "the log") when it cannot be created.
  AtomicFile(std::string path, std::string what, std::ios::openmode mode = std::ios::out);
  ~AtomicFile();  // an uncommitted file is removed
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  std::ofstream& stream() { return out_; }
  // Throws std::runtime_error naming the file if a write has failed so far (to stop early).
  void check();
  // Flushes, checks, closes and renames into place; throws std::runtime_error naming the file on a failure.
  void commit();
  const std::string& path() const { return path_; }

 private:
  [[noreturn]] void fail(const std::string& reason);
  std::string path_, tmp_, what_;
  std::ofstream out_;
  bool committed_ = false;
};

}  // namespace quietstep
