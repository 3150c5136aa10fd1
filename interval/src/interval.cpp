#include "coordkit/interval/interval.hpp"

#include <stdexcept>

namespace coordkit::interval {

std::string Interval::to_string() const {
  std::string s(1, '[');
  s.append(std::to_string(start)).append(", ").append(std::to_string(end)).push_back(']');
  return s;
}

std::vector<Interval> contiguous_intervals(int horizon) {
  if (horizon < 1) throw std::invalid_argument("contiguous_intervals: horizon must be >= 1");
  std::vector<Interval> out;
  out.reserve(static_cast<size_t>(horizon) * static_cast<size_t>(horizon + 1) / 2);
  for (int s = 1; s <= horizon; ++s)
    for (int e = s; e <= horizon; ++e) out.push_back({s, e});
  return out;
}

}  // namespace coordkit::interval
