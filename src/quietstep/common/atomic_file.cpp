#include "quietstep/common/atomic_file.h"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <utility>

namespace quietstep {

AtomicFile::AtomicFile(std::string path, std::string what, std::ios::openmode mode)
    : path_(std::move(path)), tmp_(path_ + ".tmp"), what_(std::move(what)), out_(tmp_, mode | std::ios::out) {
  if (!out_) throw std::runtime_error("cannot write " + what_ + " '" + path_ + "': " + std::strerror(errno));
}

AtomicFile::~AtomicFile() {
  if (committed_) return;
  out_.close();
  std::remove(tmp_.c_str());
}

void AtomicFile::fail(const std::string& reason) {
  out_.close();
  std::remove(tmp_.c_str());
  committed_ = true;  // nothing left to remove
  throw std::runtime_error("writing " + what_ + " '" + path_ + "' failed (" + reason + ")");
}

void AtomicFile::check() {
  if (!out_) fail("disk full or file too large?");
}

void AtomicFile::commit() {
  out_.close();  // flushes; a failed write or close leaves the stream failed
  check();
  if (std::rename(tmp_.c_str(), path_.c_str()) != 0) fail(std::string("rename: ") + std::strerror(errno));
  committed_ = true;
}

}  // namespace quietstep
