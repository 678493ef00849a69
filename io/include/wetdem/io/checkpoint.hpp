// wetdem/io/checkpoint.hpp — everything needed to continue a run bit for bit.
//
// A checkpoint is one binary file of named sections (raw little-endian arrays
// and JSON blocks):
//   meta            JSON: wetdem version, format, run state (stage, protocol
//                   states, integrator state, output table sizes), modules
//   particles/*     every per-grain column
//   cell            edges, rates, controls, targets
//   contacts/*      pairs, image shifts, flags, results and the history
//                   columns by name (checked against the loaded laws)
//   neighbours/*    reference state of the last rebuild
//   system          dt, time, step, virial, counts
// It is written at a consistent point (between two steps) to FILE.tmp, flushed
// and renamed, so a crash never leaves a half-written checkpoint.
#pragma once
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "wetdem/system.hpp"

namespace wetdem::io {

class CheckpointWriter {
 public:
  template <class T>
  void put(const std::string& name, const std::vector<T>& v) {
    put_bytes(name, v.data(), v.size() * sizeof(T));
  }
  void put_json(const std::string& name, const nlohmann::json& j);
  void put_bytes(const std::string& name, const void* data, std::size_t bytes);
  /// Writes the file atomically.
  void commit(const std::filesystem::path& file) const;

 private:
  std::string buffer_;
};

class CheckpointReader {
 public:
  explicit CheckpointReader(const std::filesystem::path& file);
  bool has(const std::string& name) const { return sections_.count(name) > 0; }
  template <class T>
  void get(const std::string& name, std::vector<T>& v) const {
    const std::string& b = section(name);
    if (b.size() % sizeof(T) != 0) throw std::runtime_error("checkpoint section " + name + " has a bad size");
    v.resize(b.size() / sizeof(T));
    if (!b.empty()) std::memcpy(v.data(), b.data(), b.size());
  }
  nlohmann::json get_json(const std::string& name) const;

 private:
  const std::string& section(const std::string& name) const;
  std::filesystem::path file_;
  std::map<std::string, std::string> sections_;
};

/// Hash of a resolved recipe without its /wetdem block: the one identity a
/// checkpoint (meta/recipe), run.json and a sweep's record agree on.
std::string recipe_identity(const nlohmann::json& recipe);

/// Saves / restores the whole System state.  load_system() expects a System
/// with the same composition already set (the history column names must
/// match) and throws std::runtime_error otherwise.
void save_system(CheckpointWriter& w, const System& s);
void load_system(const CheckpointReader& r, System& s);

}  // namespace wetdem::io
