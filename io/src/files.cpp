// File utilities (see wetdem/io/files.hpp).
#include "wetdem/io/files.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <system_error>

namespace wetdem::io {

namespace fs = std::filesystem;

namespace {

constexpr std::size_t kWriteBufferSize = std::size_t{1} << 20;  // flush to the fd every 1 MiB

std::string errno_text(int err) { return std::system_category().message(err); }

std::string quoted(const std::filesystem::path& p) { return "'" + p.string() + "'"; }

}  // namespace

AtomicFileWriter::AtomicFileWriter(std::filesystem::path file)
    : file_(std::move(file)), tmp_(file_) {
  tmp_ += ".tmp";
  fd_ = ::open(tmp_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd_ < 0) {
    const int err = errno;
    throw std::runtime_error("wetdem::io: cannot create " + quoted(tmp_) + " (to write " +
                             quoted(file_) + "): " + errno_text(err));
  }
  buf_.reserve(kWriteBufferSize);
}

AtomicFileWriter::~AtomicFileWriter() {
  if (fd_ >= 0) ::close(fd_);
  if (!committed_) {
    std::error_code ignored;
    std::filesystem::remove(tmp_, ignored);
  }
}

void AtomicFileWriter::fail(const char* what, int err) {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  std::error_code ignored;
  std::filesystem::remove(tmp_, ignored);
  throw std::runtime_error(std::string("wetdem::io: ") + what + " " + quoted(tmp_) + " (to write " +
                           quoted(file_) + "): " + errno_text(err));
}

void AtomicFileWriter::flush_buffer() {
  const char* p = buf_.data();
  std::size_t left = buf_.size();
  while (left > 0) {
    const ssize_t done = ::write(fd_, p, left);
    if (done < 0) {
      if (errno == EINTR) continue;
      fail("write failed on", errno);
    }
    p += done;
    left -= static_cast<std::size_t>(done);
  }
  buf_.clear();
}

void AtomicFileWriter::write(std::string_view data) {
  if (fd_ < 0) throw std::logic_error("wetdem::io: write after commit on " + quoted(file_));
  buf_.append(data);
  if (buf_.size() >= kWriteBufferSize) flush_buffer();
}

void AtomicFileWriter::commit() {
  if (fd_ < 0) throw std::logic_error("wetdem::io: commit called twice on " + quoted(file_));
  flush_buffer();
  // Data must be on disk before the rename makes it visible under the final name.
  if (::fsync(fd_) != 0 && errno != EINVAL) fail("fsync failed on", errno);
  const int fd = fd_;
  fd_ = -1;
  if (::close(fd) != 0) {
    const int err = errno;
    fail("close failed on", err);
  }
  std::error_code ec;
  std::filesystem::rename(tmp_, file_, ec);
  if (ec) {
    std::error_code ignored;
    std::filesystem::remove(tmp_, ignored);
    throw std::runtime_error("wetdem::io: cannot rename " + quoted(tmp_) + " to " + quoted(file_) +
                             ": " + ec.message());
  }
  committed_ = true;
}

void write_file_atomic(const std::filesystem::path& file, std::string_view content) {
  AtomicFileWriter out(file);
  out.write(content);
  out.commit();
}

std::string read_file(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + path.string() + ": " + std::strerror(errno));
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void truncate_file(const fs::path& path, std::uintmax_t size) {
  std::error_code ec;
  fs::resize_file(path, size, ec);
  if (ec) throw std::runtime_error("cannot truncate " + path.string() + ": " + ec.message());
}

namespace {

long read_pid(int fd) {
  char buf[32] = {};
  const ssize_t n = ::pread(fd, buf, sizeof buf - 1, 0);
  return n > 0 ? std::strtol(buf, nullptr, 10) : -1;
}

}  // namespace

FolderLock::FolderLock(const fs::path& dir) {
  const fs::path file = dir / kFile;
  fd_ = ::open(file.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) throw std::runtime_error("cannot create " + quoted(file) + ": " + errno_text(errno));
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    const int err = errno;
    const long pid = read_pid(fd_);
    ::close(fd_);
    fd_ = -1;
    if (err != EWOULDBLOCK) throw std::runtime_error("cannot lock " + quoted(file) + ": " + errno_text(err));
    throw FolderInUse(dir.string() + " is in use by another wetdem process" +
                      (pid > 0 ? " (pid " + std::to_string(pid) + ")" : std::string()) +
                      ": one writer per folder. Wait for it to end, or stop it (kill -TERM PID) first");
  }
  const std::string pid = std::to_string(::getpid()) + "\n";
  if (::ftruncate(fd_, 0) != 0 || ::pwrite(fd_, pid.data(), pid.size(), 0) != static_cast<ssize_t>(pid.size())) {
    const int err = errno;
    ::close(fd_);
    fd_ = -1;
    throw std::runtime_error("cannot write " + quoted(file) + ": " + errno_text(err));
  }
}

FolderLock::~FolderLock() {
  if (fd_ >= 0) ::close(fd_);  // releases the lock
}

long FolderLock::holder(const fs::path& dir) {
  const int fd = ::open((dir / kFile).c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return 0;
  if (::flock(fd, LOCK_EX | LOCK_NB) == 0) {
    ::flock(fd, LOCK_UN);
    ::close(fd);
    return 0;
  }
  const long pid = read_pid(fd);
  ::close(fd);
  return pid > 0 ? pid : -1;
}

bool empty_but_lock(const fs::path& dir) {
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec))
    if (e.path().filename() != FolderLock::kFile) return false;
  return true;
}

}  // namespace wetdem::io
