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

// The same over a family's sets themselves: anything with members c, q, fbar and excluded
// (IntervalResult, a coordinated-equilibria set).
template <class Sets>
std::optional<FamilyCoordination> solve_family(const Sets& sets, double pays_threshold) {
  std::vector<double> c, q, fbar;
  std::vector<bool> excluded;
  for (const auto& s : sets) {
    c.push_back(s.c);
    q.push_back(s.q);
    fbar.push_back(s.fbar);
    excluded.push_back(s.excluded);
  }
  return solve_family(c, q, fbar, excluded, pays_threshold);
}

}  // namespace coordkit::interval
