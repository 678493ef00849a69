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
// Layout (format 2): "WETDEMCK", u32 format, u64 number of sections, then per
// section u32 name length, name, u64 size, data, u64 checksum (hash64 of the
// name length, name, size and data).  A damaged section is refused by name;
// format 1 (no count, no checksums) is still read.  The run state in meta
// has its own version, meta/run_format (2: the stage loop's position and the
// modules' states as StateRecords, state_to_json); a run resumes only from
// run_format 2 (older checkpoints, without it, are refused).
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

#include "wetdem/state_record.hpp"
#include "wetdem/system.hpp"

namespace wetdem::io {

/// Version of the run state in a checkpoint's meta (1: before it was recorded).
inline constexpr int kRunFormat = 2;

/// A checkpoint that cannot be used: damaged, truncated, foreign, or not
/// matching the recipe.  Bad input: `wetdem run --resume` exits with status 2.
class CheckpointError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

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
  std::uint64_t count_ = 0;
};

class CheckpointReader {
 public:
  /// Reads and checks `file`; throws CheckpointError naming it.
  explicit CheckpointReader(const std::filesystem::path& file);
  /// The same from bytes; `name` is used in messages.  verify = false skips
  /// the checksums (for the fuzzer, to reach what lies behind them).
  static CheckpointReader from_bytes(std::string data, const std::string& name, bool verify = true);
  bool has(const std::string& name) const { return sections_.count(name) > 0; }
  /// The sections' names, sorted.
  std::vector<std::string> names() const {
    std::vector<std::string> out;
    for (const auto& s : sections_) out.push_back(s.first);
    return out;
  }
  /// 1: an older checkpoint without checksums.
  std::uint32_t format() const { return format_; }
  template <class T>
  void get(const std::string& name, std::vector<T>& v) const {
    const std::string& b = section(name);
    if (b.size() % sizeof(T) != 0) throw CheckpointError(where() + "section " + name + " has a bad size");
    v.resize(b.size() / sizeof(T));
    if (!b.empty()) std::memcpy(v.data(), b.data(), b.size());
  }
  nlohmann::json get_json(const std::string& name) const;
  /// "checkpoint FILE: ", the start of every message about it.
  std::string where() const { return "checkpoint " + name_ + ": "; }

 private:
  CheckpointReader() = default;
  void parse(const std::string& data, bool verify);
  const std::string& section(const std::string& name) const;
  std::string name_;
  std::uint32_t format_ = 0;
  std::map<std::string, std::string> sections_;
};

/// Hash of a resolved recipe without its /wetdem block: the one identity a
/// checkpoint (meta/recipe), run.json and a sweep's record agree on.
std::string recipe_identity(const nlohmann::json& recipe);

/// A module's StateRecord in meta: [[name, kind, value], ...] in its order,
/// each double as the 16 hex digits of its bits (exact, NaN and -0 too).
nlohmann::json state_to_json(const StateRecord& r);
/// The inverse; throws CheckpointError (prefixed by `where`) on a malformed record.
StateRecord state_from_json(const nlohmann::json& j, const std::string& where);

/// Saves / restores the whole System state.  load_system() expects a System
/// with the same composition already set (the history column names must
/// match) and throws CheckpointError otherwise.
void save_system(CheckpointWriter& w, const System& s);
void load_system(const CheckpointReader& r, System& s);

}  // namespace wetdem::io
