// wetdem/hash.hpp — the project's one hash: 64-bit FNV-1a, from the offset
// wetdem has always used (kHashSeed: the published basis without its last
// digit; kept, since every seed stream and stored identity depends on it).
//
// Used for stream seeds (random.hpp), recipe identities and checkpoint section
// checksums.  Every step is a bijection of the state, so a change of any one
// byte always changes the hash.
#pragma once
#include <cstdint>
#include <string_view>

namespace wetdem {

inline constexpr std::uint64_t kHashSeed = 1469598103934665603ULL;

/// FNV-1a of `bytes`, continuing from `h` (chain calls to hash pieces).
inline std::uint64_t hash64(std::string_view bytes, std::uint64_t h = kHashSeed) {
  for (const char c : bytes) h = (h ^ static_cast<unsigned char>(c)) * 1099511628211ULL;
  return h;
}

}  // namespace wetdem
