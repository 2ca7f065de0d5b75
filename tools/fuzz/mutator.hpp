#pragma once
// Structured mutations of a container, as an attacker would make them: an
// array's elements, bits, shape or dtype edited, metadata values replaced by
// boundary numbers or junk, parts removed or swapped. Generic: it knows
// nothing of models, so parts added to the format later are covered too.
// The result is a valid container (serialize() re-seals its checksums).
#include <string>

#include "common/random.hpp"
#include "io/container.hpp"

namespace mp::fuzz {

// Applies one random mutation; returns what it did ("gp/visual/alpha[17] = nan").
std::string mutateOnce(io::Container& c, Rng& rng);
// 1 to 3 mutations (1 most often), their descriptions joined by "; ".
std::string mutate(io::Container& c, Rng& rng);

}  // namespace mp::fuzz
