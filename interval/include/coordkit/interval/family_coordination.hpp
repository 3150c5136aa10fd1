#pragma once
// The coordination problem over a family of sets, some without members: solved over the sets
// with members (the others keep p = 0 and take no part), with its price of communication.
#include <optional>
#include <vector>

#include "coordkit/interval/coordination.hpp"
#include "coordkit/interval/price_of_communication.hpp"

namespace coordkit::interval {

struct FamilyCoordination {
  std::vector<double> p;  // per set of the family; 0 for the excluded ones
  double objective = 0.0, multiplier = 0.0, kkt_residual = 0.0;
  PriceOfCommunication price;  // over the sets with members (price.sets: their indices)
};

// Per set of the family its c, q, fbar and whether it is excluded (no members); nullopt when
// every set is excluded.
std::optional<FamilyCoordination> solve_family(const std::vector<double>& c,
                                               const std::vector<double>& q,
                                               const std::vector<double>& fbar,
                                               const std::vector<bool>& excluded,
                                               double pays_threshold);

}  // namespace coordkit::interval
