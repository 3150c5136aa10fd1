#include "coordkit/solvers/result_codec.hpp"

namespace coordkit::solvers {

void ByteWriter::put(const std::string& s) {
  put(static_cast<std::uint64_t>(s.size()));
  bytes_ += s;
}

void ByteWriter::put(const Eigen::VectorXd& v) {
  put(static_cast<std::uint64_t>(v.size()));
  bytes_.append(reinterpret_cast<const char*>(v.data()),
                static_cast<std::size_t>(v.size()) * sizeof(double));
}

void ByteWriter::put(const SemismoothNewtonResult& r) {
  put(r.status);
  put(r.z);
  put(r.natural_residual);
  put(static_cast<std::uint64_t>(r.condition_names.size()));
  for (const auto& name : r.condition_names) put(name);
  put(Eigen::VectorXd(Eigen::Map<const Eigen::VectorXd>(
      r.residual_per_condition.data(),
      static_cast<Eigen::Index>(r.residual_per_condition.size()))));
  put(r.merit);
  for (int v : {r.iterations, r.newton_steps, r.gradient_steps, r.regularized_steps,
                r.smoothing_steps, r.total_iterations, r.watchdog_restarts, r.function_evaluations,
                r.jacobian_evaluations, r.attempts})
    put(v);
  put(r.linear_solver);
  put(r.seconds);
  put(r.message);
  put(r.restarted);
}

void ByteWriter::put(const InfeasibilityTest& t) {
  put(t.locally_infeasible);
  put(t.max_violation);
  put(t.stationarity);
  put(t.worst);
  put(t.iterations);
}

std::string ByteReader::get_string() {
  const auto n = static_cast<std::size_t>(get<std::uint64_t>());
  need(n);
  std::string s = bytes_.substr(at_, n);
  at_ += n;
  return s;
}

Eigen::VectorXd ByteReader::get_vector() {
  const auto n = static_cast<std::size_t>(get<std::uint64_t>());
  if (n > (bytes_.size() - at_) / sizeof(double))
    throw std::runtime_error("a truncated block from another process");
  Eigen::VectorXd v(static_cast<Eigen::Index>(n));
  std::memcpy(v.data(), bytes_.data() + at_, n * sizeof(double));
  at_ += n * sizeof(double);
  return v;
}

SemismoothNewtonResult ByteReader::get_result() {
  SemismoothNewtonResult r;
  r.status = get<SolveStatus>();
  r.z = get_vector();
  r.natural_residual = get<double>();
  const auto names = get<std::uint64_t>();
  for (std::uint64_t k = 0; k < names; ++k) r.condition_names.push_back(get_string());
  const Eigen::VectorXd per = get_vector();
  r.residual_per_condition.assign(per.data(), per.data() + per.size());
  r.merit = get<double>();
  for (int* v : {&r.iterations, &r.newton_steps, &r.gradient_steps, &r.regularized_steps,
                 &r.smoothing_steps, &r.total_iterations, &r.watchdog_restarts,
                 &r.function_evaluations, &r.jacobian_evaluations, &r.attempts})
    *v = get<int>();
  r.linear_solver = get<LinearSolverKind>();
  r.seconds = get<double>();
  r.message = get_string();
  r.restarted = get<bool>();
  return r;
}

InfeasibilityTest ByteReader::get_test() {
  InfeasibilityTest t;
  t.locally_infeasible = get<bool>();
  t.max_violation = get<double>();
  t.stationarity = get<double>();
  t.worst = get_string();
  t.iterations = get<int>();
  return t;
}

}  // namespace coordkit::solvers
