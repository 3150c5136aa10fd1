// A multistart's state between chunks, as bytes: what `analyze --checkpoint` writes down and
// `--resume` reads back. Only what the merge has built so far: mirrors, the completeness
// estimate and the timing are computed again at the end.
#include <cstdint>

#include "coordkit/solvers/multistart.hpp"
#include "coordkit/solvers/result_codec.hpp"

namespace coordkit::solvers {

namespace {
constexpr std::uint64_t kMagic = 0x31746b706b636bULL;  // "kckpkt1"

void put_ints(ByteWriter& w, const std::vector<int>& v) {
  w.put(static_cast<std::uint64_t>(v.size()));
  for (int x : v) w.put(x);
}

std::vector<int> get_ints(ByteReader& r) {
  const auto n = r.get<std::uint64_t>();
  std::vector<int> v;
  for (std::uint64_t k = 0; k < n; ++k) v.push_back(r.get<int>());
  return v;
}
}  // namespace

std::string encode_checkpoint(const MultistartResult& r) {
  ByteWriter w;
  w.put(kMagic);
  w.put(static_cast<std::uint64_t>(r.solutions.size()));
  for (const auto& s : r.solutions) {
    w.put(s.z);
    w.put(s.hits);
    w.put(s.first_start);
    w.put(s.solve);
    w.put(s.team_cost);
    w.put(Eigen::VectorXd(Eigen::Map<const Eigen::VectorXd>(
        s.agent_costs.data(), static_cast<Eigen::Index>(s.agent_costs.size()))));
    w.put(s.origin);
  }
  put_ints(w, r.solution_of_start);
  w.put(static_cast<std::uint64_t>(r.failures_by_status.size()));
  for (const auto& [status, count] : r.failures_by_status) {
    w.put(status);
    w.put(count);
  }
  for (int v : {r.converged, r.threads_used, r.rounds, r.round_begin_solutions,
                r.rescued_by_restart, r.first_infeasible_start})
    w.put(v);
  w.put(r.stable);
  w.put(r.first_infeasible);
  w.put(static_cast<std::uint64_t>(r.discovery.size()));
  for (const auto& [starts, found] : r.discovery) {
    w.put(starts);
    w.put(found);
  }
  return w.take();
}

MultistartResult decode_checkpoint(const std::string& bytes) {
  ByteReader r(bytes);
  if (bytes.size() < sizeof kMagic || r.get<std::uint64_t>() != kMagic)
    throw std::runtime_error("not a coordkit checkpoint");
  MultistartResult out;
  const auto n = r.get<std::uint64_t>();
  for (std::uint64_t k = 0; k < n; ++k) {
    DistinctSolution s;
    s.z = r.get_vector();
    s.hits = r.get<int>();
    s.first_start = r.get<int>();
    s.solve = r.get_result();
    s.team_cost = r.get<double>();
    const Eigen::VectorXd costs = r.get_vector();
    s.agent_costs.assign(costs.data(), costs.data() + costs.size());
    s.origin = r.get_string();
    out.solutions.push_back(std::move(s));
  }
  out.solution_of_start = get_ints(r);
  const auto statuses = r.get<std::uint64_t>();
  for (std::uint64_t k = 0; k < statuses; ++k) {
    std::string status = r.get_string();
    out.failures_by_status[status] = r.get<int>();
  }
  for (int* v : {&out.converged, &out.threads_used, &out.rounds, &out.round_begin_solutions,
                 &out.rescued_by_restart, &out.first_infeasible_start})
    *v = r.get<int>();
  out.stable = r.get<bool>();
  out.first_infeasible = r.get_test();
  const auto points = r.get<std::uint64_t>();
  for (std::uint64_t k = 0; k < points; ++k) {
    const int starts = r.get<int>();
    out.discovery.emplace_back(starts, r.get<int>());
  }
  if (!r.done()) throw std::runtime_error("a checkpoint with bytes after its end");
  return out;
}

}  // namespace coordkit::solvers
