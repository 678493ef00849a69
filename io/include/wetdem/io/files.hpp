// wetdem/io/files.hpp — small file utilities shared by the outputs.
#pragma once
#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>

namespace wetdem::io {

// Writes a file atomically: data goes (buffered) to "<file>.tmp"; commit() flushes, fsyncs,
// closes and renames it to <file>. If the writer is destroyed without commit() (an exception
// unwound the stack), the temporary file is removed and <file> is left untouched.
class AtomicFileWriter {
 public:
  explicit AtomicFileWriter(std::filesystem::path file);  // opens <file>.tmp, throws on failure
  ~AtomicFileWriter();
  AtomicFileWriter(const AtomicFileWriter&) = delete;
  AtomicFileWriter& operator=(const AtomicFileWriter&) = delete;

  void write(std::string_view data);  // buffered; throws std::runtime_error on write failure
  void commit();                      // throws std::runtime_error; at most once

  const std::filesystem::path& path() const { return file_; }
  const std::filesystem::path& temp_path() const { return tmp_; }

 private:
  void flush_buffer();
  [[noreturn]] void fail(const char* what, int err);

  std::filesystem::path file_, tmp_;
  int fd_ = -1;
  std::string buf_;
  bool committed_ = false;
};

/// Another process holds a folder's lock.
class FolderInUse : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// One writer per folder: an exclusive flock on DIR/wetdem.lock, held while
/// the object lives and released by the kernel when the process dies.  The
/// file holds the holder's pid; it is never removed.
class FolderLock {
 public:
  static constexpr const char* kFile = "wetdem.lock";
  /// Takes the lock at once or throws FolderInUse naming the holder.
  explicit FolderLock(const std::filesystem::path& dir);
  ~FolderLock();
  FolderLock(const FolderLock&) = delete;
  FolderLock& operator=(const FolderLock&) = delete;
  /// The pid of the process holding DIR's lock (-1 if unknown), 0 if none.
  static long holder(const std::filesystem::path& dir);

 private:
  int fd_ = -1;
};

/// Whether `dir` holds nothing but (possibly) its lock file.
bool empty_but_lock(const std::filesystem::path& dir);

/// Writes `content` to `path` atomically with an AtomicFileWriter: a crash
/// never leaves a truncated file under the final name.
void write_file_atomic(const std::filesystem::path& path, std::string_view content);
/// Reads a whole file; throws std::runtime_error naming the file.
std::string read_file(const std::filesystem::path& path);
/// Truncates `path` to `size` bytes (used when resuming).
void truncate_file(const std::filesystem::path& path, std::uintmax_t size);

}  // namespace wetdem::io
