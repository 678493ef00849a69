// wetdem/io/files.hpp — small file utilities shared by the outputs.
#pragma once
#include <filesystem>
#include <string>

namespace wetdem::io {

/// Writes `content` to `path` atomically: path.tmp is written and flushed to
/// disk, then renamed over `path`.  Throws std::runtime_error naming the file.
void write_file_atomic(const std::filesystem::path& path, const std::string& content);
/// Reads a whole file; throws std::runtime_error naming the file.
std::string read_file(const std::filesystem::path& path);
/// Truncates `path` to `size` bytes (used when resuming).
void truncate_file(const std::filesystem::path& path, std::uintmax_t size);

}  // namespace wetdem::io
