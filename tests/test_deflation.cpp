// Finding every solution: deflation, symmetry completion, completeness estimates.
#include <gtest/gtest.h>

#include <set>

#include "coordkit/interval/analysis.hpp"
#include "coordkit/problems/parse.hpp"
#include "test_support.hpp"

namespace cp = coordkit::problems;
namespace cs = coordkit::solvers;
namespace ci = coordkit::interval;

namespace {

// n agents, agent i choosing z_i, team cost sum_i P(z_i) with P' = z^3 - z: the first-order
// points are {-1, 0, 1}^n, 3^n of them, known in closed form.
cp::CompiledGame product_roots(int n) {
  cp::Game g;
  for (int i = 0; i < n; ++i) g.add_agent("r" + std::to_string(i)).add_control("z");
  for (int i = 0; i < n; ++i) {
    const std::string z = "r" + std::to_string(i) + ".z";
    g.add_team_term(cp::parse_expression(z + "^4 / 4 - " + z + "^2 / 2"));
  }
  return cp::compile(g);
}

// How many of the closed-form roots a set of solutions contains.
int roots_found(const cs::MultistartResult& r, int n) {
  std::set<std::vector<int>> found;
  for (const auto& s : r.solutions) {
    std::vector<int> key;
    bool root = true;
    for (int i = 0; i < n; ++i) {
      const double v = s.z(i);
      const double nearest = std::round(v);
      root = root && std::abs(v - nearest) < 1e-9 && std::abs(nearest) <= 1;
      key.push_back(static_cast<int>(nearest));
    }
    if (root) found.insert(key);
  }
  return static_cast<int>(found.size());
}

}  // namespace

TEST(Deflation, FindsEveryRootOfAClosedFormSystemWhereMultistartDoesNot) {
  const int n = 3;  // 27 roots
  const auto g = product_roots(n);
  cs::MultistartSettings s;
  s.symmetry_completion = false;  // count what each search finds by itself
  cs::DeflationSettings d;
  d.starts = 10;
  d.round = 1;  // one search after the other: each deflates every root found before it
  cs::MultistartResult deflated;
  const auto st = cs::run_deflation(g, s, d, deflated);
  EXPECT_EQ(roots_found(deflated, n), 27) << st.solves << " solves";
  EXPECT_EQ(static_cast<int>(deflated.solutions.size()), 27);
  EXPECT_EQ(st.polish_failed, 0);
  for (const auto& sol : deflated.solutions) EXPECT_LE(sol.solve.natural_residual, 1e-10);
  // Plain multistart with the same number of Newton solves.
  s.starts = st.solves;
  const auto plain = cs::run_multistart(g, s);
  EXPECT_LT(roots_found(plain, n), 27) << "plain multistart with " << st.solves << " solves";
  std::printf("closed form, 27 roots: deflation %d in %d solves, multistart %d in %d solves\n",
              roots_found(deflated, n), st.solves, roots_found(plain, n), s.starts);
}

// Rounds of 8 searches in parallel (the default): nearly as many roots for about as many solves
// as one search after the other (measured: 26 of 27 in 66 solves against 27 in 64).
TEST(Deflation, RoundsOfSearchesFindAboutAsMuchForAboutAsManySolves) {
  const auto g = product_roots(3);
  cs::MultistartSettings s;
  s.symmetry_completion = false;
  cs::DeflationSettings d;
  d.starts = 10;
  ASSERT_EQ(d.round, 8);
  cs::MultistartResult one_by_one, in_rounds;
  d.round = 1;
  const auto sequential = cs::run_deflation(g, s, d, one_by_one);
  d.round = 8;
  s.threads = 2;
  const auto rounds = cs::run_deflation(g, s, d, in_rounds);
  EXPECT_GE(roots_found(in_rounds, 3), 26);
  EXPECT_LE(rounds.solves, sequential.solves * 3 / 2);
  EXPECT_EQ(rounds.starts, 10);
  EXPECT_EQ(rounds.found, static_cast<int>(in_rounds.solutions.size()));
  // Threads do not change the outcome.
  s.threads = 1;
  cs::MultistartResult serial;
  const auto again = cs::run_deflation(g, s, d, serial);
  ASSERT_EQ(serial.solutions.size(), in_rounds.solutions.size());
  for (size_t k = 0; k < serial.solutions.size(); ++k)
    EXPECT_EQ(serial.solutions[k].z, in_rounds.solutions[k].z);
  EXPECT_EQ(again.solves, rounds.solves);
  EXPECT_EQ(again.discovery, rounds.discovery);
}

TEST(Deflation, KojimaShindoBothSolutionsFromOneStart) {
  const auto g = coordkit::test::compile_data("mcp/kojima_shindo.yaml");
  cs::MultistartSettings s;
  cs::DeflationSettings d;
  cs::MultistartResult out;
  cs::run_deflation_from(g, s, d, {Eigen::VectorXd::Ones(4)}, out);  // the standard start
  ASSERT_EQ(out.solutions.size(), 2u);
  const Eigen::Vector4d s1(1, 0, 3, 0), s2(std::sqrt(6.0) / 2, 0, 0, 0.5);
  int matched = 0;
  for (const auto& sol : out.solutions) {
    EXPECT_LE(sol.solve.natural_residual, 1e-10);
    matched += ((sol.z - s1).lpNorm<Eigen::Infinity>() < 1e-8 ||
                (sol.z - s2).lpNorm<Eigen::Infinity>() < 1e-8)
                   ? 1
                   : 0;
    EXPECT_EQ(sol.origin, "deflation");
  }
  EXPECT_EQ(matched, 2);
}

TEST(Deflation, PaperT10CombinationFindsEverythingPlainStartsFindWithFewerSolves) {
  const auto g = coordkit::test::compile_data("paper/dynamic_T10.yaml");
  ci::AnalysisSettings plain;
  plain.multistart.starts = 2000;
  plain.multistart.symmetry_completion = false;
  const auto a = ci::run_analysis(g, plain);
  ci::AnalysisSettings both;
  both.search = ci::Search::Both;
  // 600 starts: with 400 the set depended on rounding (a change of the arithmetic that left the
  // 2000-start set intact lost one rare mirror pair from it).
  both.multistart.starts = 600;
  both.deflation.starts = 60;
  const auto b = ci::run_analysis(g, both);
  const int n = static_cast<int>(g.num_variables());
  for (const auto& s : a.multistart.solutions) {
    bool found = false;
    for (const auto& t : b.multistart.solutions)
      found |= (s.z.head(n) - t.z.head(n)).lpNorm<Eigen::Infinity>() < 1e-6;
    EXPECT_TRUE(found) << "cost " << s.team_cost;
  }
  // Solves: the multistart's starts, the deflation's solves and the mirror-image polishes.
  const int solves = both.multistart.starts + b.deflation.solves + b.multistart.symmetry_solves;
  EXPECT_LT(solves, 2000);
  std::printf("T = 10: plain 2000 starts %zu solutions; both %zu solutions in about %d solves\n",
              a.multistart.solutions.size(), b.multistart.solutions.size(), solves);
}

TEST(SymmetryCompletion, AddsMirrorImagesWithZeroHits) {
  const auto g = coordkit::test::compile_data("paper/static.yaml");
  cs::MultistartSettings s;
  s.starts = 1;  // one start reaches one of the two coordinated solutions ...
  const auto r = cs::run_multistart(g, s);
  ASSERT_EQ(r.solutions.size(), 2u);  // ... and its mirror image is added
  EXPECT_EQ(r.mirror_solutions_added, 1);
  EXPECT_EQ(r.solutions[1].origin, "mirror");
  EXPECT_EQ(r.solutions[1].hits, 0);
  EXPECT_NEAR(r.solutions[1].z(0), r.solutions[0].z(1), 1e-12);
  EXPECT_EQ(r.solutions[0].mirrors, std::vector<int>{1});
}

TEST(Completeness, GoodTuringOnAKnownHitDistribution) {
  EXPECT_DOUBLE_EQ(cs::good_turing({1, 1, 3, 5}, 10), 0.2);
  EXPECT_DOUBLE_EQ(cs::good_turing({4, 6}, 10), 0.0);
  EXPECT_DOUBLE_EQ(cs::good_turing({}, 0), 1.0);  // nothing converged: nothing is known
  // In an analysis: the estimate and the discovery curve agree with the hit counts.
  const auto g = coordkit::test::compile_data("paper/dynamic_T10.yaml");
  cs::MultistartSettings s;
  s.starts = 300;
  s.symmetry_completion = false;
  const auto r = cs::run_multistart(g, s);
  int singletons = 0;
  for (const auto& sol : r.solutions) singletons += sol.hits == 1;
  EXPECT_DOUBLE_EQ(r.good_turing, static_cast<double>(singletons) / r.converged);
  EXPECT_GT(r.good_turing, 0.0);  // 300 starts of T = 10 leave solutions seen once
  ASSERT_GE(r.discovery.size(), 2u);
  EXPECT_EQ(r.discovery.front(), (std::pair<int, int>{0, 0}));
  EXPECT_EQ(r.discovery.back(), (std::pair<int, int>{300, static_cast<int>(r.solutions.size())}));
  for (size_t k = 1; k < r.discovery.size(); ++k)
    EXPECT_GE(r.discovery[k].second, r.discovery[k - 1].second);
}

TEST(Completeness, UntilStableAddsRoundsUntilNothingNewAppears) {
  const auto g = coordkit::test::compile_data("paper/dynamic_T6.yaml");
  cs::MultistartSettings s;
  s.starts = 40;
  s.until_stable = true;
  s.symmetry_completion = false;
  const auto r = cs::run_multistart(g, s);
  EXPECT_GE(r.rounds, 1);
  EXPECT_EQ(static_cast<int>(r.solution_of_start.size()) % 40, 0);
  // The last round found nothing new: the last discovery is before it.
  ASSERT_GE(r.discovery.size(), 2u);
  EXPECT_LE(r.discovery[r.discovery.size() - 2].first,
            static_cast<int>(r.solution_of_start.size()) - 40);
}

// Checkpoints (analyze --checkpoint / --resume): resumed from any state it reported -- after
// the first round's chunk, after a round's chunk before its verdict, after a verdict -- and sent
// through bytes, the until_stable search ends exactly where the unstopped one did.
TEST(Completeness, ResumedFromAnyCheckpointTheSearchEndsTheSame) {
  const auto g = coordkit::test::compile_data("paper/dynamic_T6.yaml");
  cs::MultistartSettings s;
  s.starts = 40;
  s.until_stable = true;
  s.symmetry_completion = false;
  std::vector<std::string> states;
  s.on_progress = [&](const cs::MultistartResult& r) {
    states.push_back(cs::encode_checkpoint(r));
  };
  const auto whole = cs::run_multistart(g, s);
  ASSERT_GE(whole.rounds, 1);
  ASSERT_GE(states.size(), 3u);
  s.on_progress = nullptr;
  for (size_t k = 0; k < states.size(); ++k) {
    const cs::MultistartResult state = cs::decode_checkpoint(states[k]);
    s.resume_from = &state;
    const auto r = cs::run_multistart(g, s);
    ASSERT_EQ(r.solutions.size(), whole.solutions.size()) << "state " << k;
    for (size_t j = 0; j < r.solutions.size(); ++j) {
      EXPECT_EQ(r.solutions[j].z, whole.solutions[j].z);
      EXPECT_EQ(r.solutions[j].hits, whole.solutions[j].hits);
      EXPECT_EQ(r.solutions[j].solve.iterations, whole.solutions[j].solve.iterations);
    }
    EXPECT_EQ(r.solution_of_start, whole.solution_of_start) << "state " << k;
    EXPECT_EQ(r.discovery, whole.discovery) << "state " << k;
    EXPECT_EQ(r.rounds, whole.rounds) << "state " << k;
    EXPECT_EQ(r.failures_by_status, whole.failures_by_status);
    EXPECT_EQ(r.good_turing, whole.good_turing);
  }
  EXPECT_THROW(cs::decode_checkpoint("not a checkpoint"), std::runtime_error);
  EXPECT_THROW(cs::decode_checkpoint(states[0].substr(0, states[0].size() / 2)),
               std::runtime_error);
}

// A raised cancel flag (the Python module's Ctrl-C): the deflated search starts nothing and the
// analysis throws Cancelled instead of classifying; without the flag the same search runs.
TEST(Cancel, StopsTheDeflatedSearchAndTheAnalysis) {
  const auto g = product_roots(3);
  ci::AnalysisSettings s;
  s.search = ci::Search::Deflation;
  s.deflation.starts = 5;
  std::atomic<bool> cancel{true};
  s.multistart.cancel = &cancel;
  cs::MultistartResult out;
  const auto stopped = cs::run_deflation(g, s.multistart, s.deflation, out);
  EXPECT_EQ(stopped.starts, 0);
  EXPECT_EQ(stopped.solves, 0);
  EXPECT_THROW(ci::run_analysis(g, s), cs::Cancelled);
  cancel = false;
  const auto a = ci::run_analysis(g, s);
  EXPECT_EQ(a.deflation.starts, 5);
  EXPECT_EQ(roots_found(a.multistart, 3), 27);  // 27 roots from 5 deflated starts
}
