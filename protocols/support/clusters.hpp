// Connected clusters of grains joined by interactions (contacts or menisci),
// by union–find over the pairs of the last force evaluation.
#pragma once
#include <cstddef>

#include "wetdem/system.hpp"

namespace wetdem::protocols {

struct ClusterStats {
  std::size_t clusters = 0;  ///< number of connected clusters (an isolated grain is one)
  std::size_t largest = 0;   ///< grains in the largest cluster
};

ClusterStats cluster_stats(const System& s);

}  // namespace wetdem::protocols
