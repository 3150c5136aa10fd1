#pragma once
// The nominal distribution q from an expression (the setting `nominal_q`): the team's natural
// communication availability per set S (and coalition C), instead of the uniform one. The
// expression may use
//   start, end, length   of S (first and last stage, |S|; for a set that is not contiguous,
//                        start and end are its first and last stage),
//   size                 |C|, the number of agents that coordinate,
//   distance             the mean over the stages t of S and over C's pairs of the distance
//                        between the agents' positions at stage t in the reference solution (the
//                        solution of least team cost that is not rejected); robot problems only
//                        (agents with a body, or with states px and py),
//   T and the game's parameters.
// Its values (>= 0, finite, not all 0) are normalised over the family (and the coalitions).
#include <Eigen/Dense>
#include <string>
#include <vector>

#include "coordkit/problems/compiled_game.hpp"

namespace coordkit::interval {

// "" when `text` is an expression of the names above for `game`, else why not (with the
// character offset in `offset`).
std::string check_nominal(const problems::CompiledGame& game, const std::string& text,
                          int* offset = nullptr);

// The expression's value for each (coalition, stages) of `sets`; `reference` holds the decision
// variables of the reference solution (empty: none; distance is then 0). Throws
// std::invalid_argument for a value that is negative or not finite, or when every value is 0.
std::vector<double> nominal_values(const problems::CompiledGame& game, const std::string& text,
                                   const std::vector<std::vector<int>>& coalitions,
                                   const std::vector<std::vector<int>>& sets,
                                   const Eigen::VectorXd& reference);

}  // namespace coordkit::interval
