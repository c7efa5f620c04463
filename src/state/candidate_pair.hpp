#pragma once
#include <cstdint>

namespace dustdem {

// Two particles within the Verlet cutoff that are not (yet) in contact.
struct CandidatePair {
  std::int32_t a, b;  // storage indices
};

}  // namespace dustdem
