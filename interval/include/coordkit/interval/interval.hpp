#pragma once
// Time intervals S = [start, end] of stages (1-based, inclusive, as users see them) and the
// families the coordination problem ranges over.
#include <string>
#include <vector>

namespace coordkit::interval {

struct Interval {
  int start = 1;  // first stage, 1-based
  int end = 1;    // last stage, inclusive
  int length() const { return end - start + 1; }
  bool contains(int stage) const { return start <= stage && stage <= end; }
  // True when every stage of `other` is in this interval.
  bool contains(const Interval& other) const { return start <= other.start && other.end <= end; }
  std::string to_string() const;  // "[3, 8]"
  bool operator==(const Interval&) const = default;
};

// Every contiguous interval of 1..T, ordered by start, then by end: T (T + 1) / 2 of them.
std::vector<Interval> contiguous_intervals(int horizon);

}  // namespace coordkit::interval
