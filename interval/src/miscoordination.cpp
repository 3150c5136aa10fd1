#include "coordkit/interval/miscoordination.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <span>

#include "coordkit/interval/analysis.hpp"
#include "coordkit/solvers/parallel_for.hpp"

namespace coordkit::interval {

namespace {

// Evaluates mixed profiles: per agent, which solution it executes.
class ProfileEvaluator {
 public:
  ProfileEvaluator(const problems::CompiledGame& g, const Analysis& a, std::vector<int> ids)
      : g_(g), a_(a), ids_(std::move(ids)), ws_(g.make_workspace()) {
    x_.resize(g.num_variables());
    f_.resize(g.num_objectives());
    c_.resize(g.num_constraints());
  }

  // choice[agent]: an index into ids_.
  MixedProfile evaluate(std::span<const int> choice) {
    const auto& vars = g_.variables();
    for (size_t v = 0; v < vars.size(); ++v) {
      const int id = ids_[static_cast<size_t>(choice[static_cast<size_t>(vars[v].agent)])];
      x_[v] = a_.multistart.solutions[static_cast<size_t>(id)].z(static_cast<Eigen::Index>(v));
    }
    g_.follow_dynamics(x_, ws_);  // the states of the mixed controls (constrained formulation)
    g_.evaluate(x_, f_, c_, ws_);
    MixedProfile p;
    p.team_cost = g_.team_cost(f_);
    size_t worst = c_.size();
    for (size_t j = 0; j < c_.size(); ++j) {
      const bool ineq = g_.constraints()[j].kind == problems::ConstraintKind::Inequality;
      const double v = ineq ? std::max(0.0, -c_[j]) : std::abs(c_[j]);
      if (v > p.max_violation) {
        p.max_violation = v;
        worst = j;
      }
    }
    // The label once, not at every larger violation (23 000 profiles of the three robots).
    if (worst < c_.size()) p.worst = g_.constraints()[worst].label;
    return p;
  }

 private:
  const problems::CompiledGame& g_;
  const Analysis& a_;
  std::vector<int> ids_;
  problems::CompiledGame::Workspace ws_;
  std::vector<double> x_, f_, c_;
};

}  // namespace

Miscoordination miscoordination(const problems::CompiledGame& game, const Analysis& a,
                                long long max_profiles, std::uint64_t seed) {
  Miscoordination out;
  const std::vector<double> hits = hit_weights(a.multistart);
  double total = 0;
  for (size_t id = 0; id < a.classified.size(); ++id) {
    if (!a.classified[id].agents_pass()) continue;
    out.solutions.push_back(static_cast<int>(id));
    out.weights.push_back(hits[id]);
    total += hits[id];
  }
  const int N = static_cast<int>(game.num_agents());
  const auto K = static_cast<int>(out.solutions.size());
  if (N < 2 || K == 0 || max_profiles <= 0) return {};
  for (double& w : out.weights) w /= total;
  for (int k = 0; k < K; ++k)
    out.agreed_cost +=
        out.weights[static_cast<size_t>(k)] *
        a.multistart.solutions[static_cast<size_t>(out.solutions[static_cast<size_t>(k)])]
            .team_cost;

  // The profiles, in order: every profile (K^N) when there are few enough, else seeded samples of
  // independent picks; then every "one agent out of step" profile. They are evaluated on the
  // analysis' threads (one evaluator each) and summed in this order: the same sums as one thread.
  const auto n = static_cast<size_t>(N);
  std::vector<int> choices;
  std::vector<double> weight_of;
  double all = 1;
  for (int i = 0; i < N && all <= static_cast<double>(max_profiles); ++i) all *= K;
  std::vector<int> choice(n, 0);
  if (all <= static_cast<double>(max_profiles)) {
    for (;;) {
      double w = 1;
      for (int c : choice) w *= out.weights[static_cast<size_t>(c)];
      choices.insert(choices.end(), choice.begin(), choice.end());
      weight_of.push_back(w);
      int i = 0;
      while (i < N && ++choice[static_cast<size_t>(i)] == K) choice[static_cast<size_t>(i++)] = 0;
      if (i == N) break;
    }
  } else {
    out.sampled = true;
    std::mt19937_64 rng(seed ^ 0x6d6973636f6f7264ULL);
    std::discrete_distribution<int> pick(out.weights.begin(), out.weights.end());
    for (long long s = 0; s < max_profiles; ++s) {
      for (int& c : choice) c = pick(rng);
      choices.insert(choices.end(), choice.begin(), choice.end());
      weight_of.push_back(1.0);
    }
  }
  const size_t mixed = weight_of.size();
  for (int i = 0; i < N; ++i)
    for (int k = 0; k < K; ++k)
      for (int l = 0; l < K; ++l) {
        if (k == l) continue;
        std::fill(choice.begin(), choice.end(), l);
        choice[static_cast<size_t>(i)] = k;
        choices.insert(choices.end(), choice.begin(), choice.end());
      }
  std::vector<MixedProfile> evaluated(choices.size() / n);
  solvers::parallel_for(
      evaluated.size(), solvers::usable_threads(a.multistart.threads_used),
      [&] { return ProfileEvaluator(game, a, out.solutions); },
      [&](ProfileEvaluator& eval, size_t p) {
        evaluated[p] = eval.evaluate(std::span<const int>(choices.data() + p * n, n));
      });
  double sum = 0, feasible_sum = 0, feasible_weight = 0, violated = 0, weight = 0;
  for (size_t p = 0; p < mixed; ++p) {
    const double w = weight_of[p];
    sum += w * evaluated[p].team_cost;
    weight += w;
    if (evaluated[p].max_violation > out.tolerance) {
      violated += w;
    } else {
      feasible_sum += w * evaluated[p].team_cost;
      feasible_weight += w;
    }
    ++out.profiles;
  }
  out.expected_cost = sum / weight;
  out.violation_probability = violated / weight;
  out.feasible_expected_cost = feasible_weight > 0 ? feasible_sum / feasible_weight
                                                   : std::numeric_limits<double>::quiet_NaN();
  // One agent out of step: agent i executes solution k while the others execute l.
  size_t p = mixed;
  for (int i = 0; i < N; ++i)
    for (int k = 0; k < K; ++k)
      for (int l = 0; l < K; ++l) {
        if (k == l) continue;
        MixedProfile& e = evaluated[p++];
        e.agent = i;
        e.executes = out.solutions[static_cast<size_t>(k)];
        e.others = out.solutions[static_cast<size_t>(l)];
        out.pairs.push_back(std::move(e));
      }
  return out;
}

}  // namespace coordkit::interval
