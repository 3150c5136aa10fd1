// The paper's analysis end to end (Algorithm 1, Sections 3-5): first-order solutions, their
// classification, coordination intervals and p*, checked against the paper's statements.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <set>

#include "coordkit/interval/analysis.hpp"
#include "coordkit/problems/loader.hpp"
#include "coordkit/problems/parse.hpp"
#include "coordkit/solvers/mersenne_twister.hpp"
#include "coordkit/solvers/seed_sequence.hpp"
#include "test_support.hpp"

namespace cp = coordkit::problems;
namespace ci = coordkit::interval;
namespace cc = coordkit::classify;

namespace {

ci::Analysis analyse(const cp::CompiledGame& g, int starts, std::uint64_t seed = 1, int threads = 0,
                     ci::Family family = ci::Family::Contiguous) {
  ci::AnalysisSettings s;
  s.multistart.starts = starts;
  s.multistart.seed = seed;
  s.multistart.threads = threads;
  s.coordination.family = family;
  return ci::run_analysis(g, s);
}

bool agents_pd(const ci::ClassifiedSolution& c) {
  for (const auto& b : c.verdict.agents)
    if (!b.positive_definite) return false;
  return true;
}

// Sign changes of a.z - b.z along a solution's trajectory (the robots swap sides).
int swaps(const cp::CompiledGame& g, const Eigen::VectorXd& z) {
  auto ws = g.make_workspace();
  std::vector<double> x(z.data(), z.data() + g.num_variables()), s(g.states().size());
  g.state_trajectory(x, s, ws);
  std::map<int, double> za, zb;
  for (size_t k = 0; k < s.size(); ++k)
    (g.states()[k].agent == 0 ? za : zb)[g.states()[k].stage] = s[k];
  int changes = 0;
  double last = 0;
  for (const auto& [t, v] : za) {
    const double d = v - zb[t];
    if (std::abs(d) < 1e-9) continue;
    if (last != 0 && (d > 0) != (last > 0)) ++changes;
    last = d;
  }
  return changes;
}

}  // namespace

TEST(PaperStaticGame, ThreeSolutionsTwoCoordinatedOneNash) {
  const auto g = coordkit::test::compile_data("paper/static.yaml");
  const auto a = analyse(g, 200);
  const double c = std::sqrt(1.5 * 1.5 / 4 * std::log(2 / (0.5 * 1.5 * 1.5)));
  int coordinated = 0, uncoordinated = 0;
  for (size_t id = 0; id < a.multistart.solutions.size(); ++id) {
    const auto& s = a.multistart.solutions[id];
    const auto& v = a.classified[id].verdict;
    if (!agents_pd(a.classified[id])) continue;
    if (v.solution_class == cc::SolutionClass::Coordinated) {
      ++coordinated;
      EXPECT_NEAR(std::abs(s.z(0)), c, 1e-9);
      EXPECT_NEAR(s.z(1), -s.z(0), 1e-9);
      EXPECT_NEAR(s.team_cost, 0.886, 5e-4);
      EXPECT_GT(v.full.min_eigenvalue, 0.0);
    } else {
      ++uncoordinated;
      EXPECT_EQ(v.solution_class, cc::SolutionClass::Uncoordinated);
      EXPECT_NEAR(s.z.norm(), 0.0, 1e-9);
      EXPECT_NEAR(s.team_cost, 1.000, 5e-4);
      EXPECT_NEAR(v.full.min_eigenvalue, 1.0 / 9 - 8.0 / 9, 1e-9);  // indefinite
    }
  }
  EXPECT_EQ(coordinated, 2);
  EXPECT_EQ(uncoordinated, 1);
  EXPECT_EQ(a.multistart.solutions.size(), 3u);
}

TEST(PaperRemark, OriginIsCoordinatedOnEveryPairButNotOnAllThree) {
  const auto g = coordkit::test::compile_data("paper/remark_quadratic.yaml");
  const auto a = analyse(g, 20, 1, 0, ci::Family::AllSubsets);
  ASSERT_EQ(a.multistart.solutions.size(), 1u);  // a quadratic with a nonsingular Hessian
  EXPECT_LT(a.multistart.solutions[0].z.norm(), 1e-12);
  ASSERT_EQ(a.intervals.size(), 7u);
  for (const auto& I : a.intervals) {
    const bool member = !I.members.empty();
    EXPECT_EQ(member, I.stages.size() <= 2) << "stages of size " << I.stages.size();
  }
  // The maximal coordinated sets are exactly the three pairs.
  const auto& maximal = a.classified[0].maximal_sets;
  EXPECT_EQ(maximal, (std::vector<std::vector<int>>{{1, 2}, {1, 3}, {2, 3}}));
}

class PaperT6 : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    game_ = new cp::CompiledGame(coordkit::test::compile_data("paper/dynamic_T6.yaml"));
    analysis_ = new ci::Analysis(analyse(*game_, 1000));
  }
  static void TearDownTestSuite() {
    delete analysis_;
    delete game_;
  }
  static cp::CompiledGame* game_;
  static ci::Analysis* analysis_;
};
cp::CompiledGame* PaperT6::game_ = nullptr;
ci::Analysis* PaperT6::analysis_ = nullptr;

TEST_F(PaperT6, TwoCoordinatedSolutionsOfDifferentCost) {
  std::set<long> costs;  // in units of 1e-6
  for (size_t id = 0; id < analysis_->multistart.solutions.size(); ++id)
    if (analysis_->classified[id].verdict.solution_class == cc::SolutionClass::Coordinated)
      costs.insert(std::lround(analysis_->multistart.solutions[id].team_cost * 1e6));
  EXPECT_EQ(costs.size(), 2u);
}

TEST_F(PaperT6, AnUncoordinatedSolutionSwapsPositionsUnnecessarily) {
  double best_coordinated = 1e300;
  for (size_t id = 0; id < analysis_->multistart.solutions.size(); ++id)
    if (analysis_->classified[id].verdict.solution_class == cc::SolutionClass::Coordinated)
      best_coordinated = std::min(best_coordinated, analysis_->multistart.solutions[id].team_cost);
  int found = 0;
  for (size_t id = 0; id < analysis_->multistart.solutions.size(); ++id) {
    const auto& s = analysis_->multistart.solutions[id];
    if (analysis_->classified[id].verdict.solution_class != cc::SolutionClass::Uncoordinated)
      continue;
    EXPECT_GT(s.team_cost, best_coordinated + 1.0);  // suboptimal
    if (swaps(*game_, s.z) >= 1) ++found;
  }
  EXPECT_GE(found, 1);
  // The best coordinated solution does not swap.
  for (size_t id = 0; id < analysis_->multistart.solutions.size(); ++id)
    if (std::abs(analysis_->multistart.solutions[id].team_cost - best_coordinated) < 1e-9) {
      EXPECT_EQ(swaps(*game_, analysis_->multistart.solutions[id].z), 0);
    }
}

TEST_F(PaperT6, EverySolutionHasItsMirrorImage) {
  const auto& sols = analysis_->multistart.solutions;
  for (size_t id = 0; id < sols.size(); ++id) {
    if (analysis_->classified[id].verdict.solution_class == cc::SolutionClass::Rejected) continue;
    ASSERT_EQ(sols[id].mirrors.size(), 1u) << "solution " << id;
    const int m = sols[id].mirrors[0];
    EXPECT_NE(m, static_cast<int>(id));
    EXPECT_NEAR(sols[static_cast<size_t>(m)].team_cost, sols[id].team_cost, 1e-9);
    EXPECT_EQ(sols[static_cast<size_t>(m)].mirrors, std::vector<int>{static_cast<int>(id)});
  }
}

TEST_F(PaperT6, CoordinationPutsMostMassOnShortIntervalsContaining4And5) {
  const auto& I = analysis_->intervals;
  ASSERT_TRUE(analysis_->coordination_solved);
  EXPECT_LE(analysis_->coordination_kkt_residual, 1e-12);
  size_t best = 0;
  double mass_45 = 0, total = 0;
  for (size_t k = 0; k < I.size(); ++k) {
    total += I[k].p;
    if (I[k].p > I[best].p) best = k;
    if (I[k].start <= 4 && I[k].end >= 5) mass_45 += I[k].p;
  }
  EXPECT_NEAR(total, 1.0, 1e-12);
  EXPECT_EQ(I[best].start, 4);  // the most mass is on {4, 5} itself
  EXPECT_EQ(I[best].end, 5);
  EXPECT_GT(mass_45, 0.5);
  // Among the intervals containing {4, 5}, a longer one never gets more mass than one it contains.
  for (const auto& a : I)
    for (const auto& b : I)
      if (a.start <= 4 && a.end >= 5 && b.start <= a.start && b.end >= a.end &&
          b.stages.size() > a.stages.size()) {
        EXPECT_LE(b.p, a.p + 1e-12);
      }
}

TEST(Multistart, ReportDoesNotDependOnTheThreadCount) {
  const auto g = coordkit::test::compile_data("paper/dynamic_T6.yaml");
  const auto one = analyse(g, 300, 7, 1), many = analyse(g, 300, 7, 4);
  ASSERT_EQ(one.multistart.solutions.size(), many.multistart.solutions.size());
  EXPECT_EQ(one.multistart.solution_of_start, many.multistart.solution_of_start);
  for (size_t k = 0; k < one.multistart.solutions.size(); ++k) {
    EXPECT_EQ(one.multistart.solutions[k].z, many.multistart.solutions[k].z);  // bit-identical
    EXPECT_EQ(one.multistart.solutions[k].hits, many.multistart.solutions[k].hits);
  }
  for (size_t k = 0; k < one.intervals.size(); ++k)
    EXPECT_EQ(one.intervals[k].p, many.intervals[k].p);
}

TEST(Multistart, EnoughStartsFindTheSameSolutionsForDifferentSeeds) {
  const auto g = coordkit::test::compile_data("paper/dynamic_T6.yaml");
  const auto a = analyse(g, 1500, 1), b = analyse(g, 1500, 2);
  ASSERT_EQ(a.multistart.solutions.size(), b.multistart.solutions.size());
  for (const auto& s : a.multistart.solutions) {
    bool found = false;
    for (const auto& t : b.multistart.solutions)
      found |= (s.z - t.z).lpNorm<Eigen::Infinity>() < 1e-6;
    EXPECT_TRUE(found) << "cost " << s.team_cost;
  }
}

TEST(Multistart, FailedStartsAreCountedNotDropped) {
  const auto g = coordkit::test::compile_data("paper/dynamic_T10.yaml");
  ci::AnalysisSettings s;
  s.multistart.starts = 100;
  s.multistart.newton.max_iterations = 3;  // most starts cannot converge in 3 iterations
  s.multistart.interior_point_rescue = false;
  const auto a = ci::run_analysis(g, s);
  int failed = 0;
  for (const auto& [status, count] : a.multistart.failures_by_status) failed += count;
  EXPECT_GT(failed, 0);
  EXPECT_EQ(failed + a.multistart.converged, 100);
  EXPECT_EQ(a.multistart.failures_by_status.count("iteration limit"), 1u);
}

TEST(Classification, IntervalSweepAgreesWithEigenvaluesOfEverySubBlock) {
  const auto g = coordkit::test::compile_data("paper/dynamic_T10.yaml");
  const auto a = analyse(g, 200);
  const auto stages = ci::stage_variables(g);
  auto ws = g.make_workspace();
  for (size_t id = 0; id < a.multistart.solutions.size(); ++id) {
    const auto& z = a.multistart.solutions[id].z;
    std::vector<double> x(z.data(), z.data() + g.num_variables()), h(g.hessian_pattern().nnz());
    g.lagrangian_hessian(0, x, {}, h, ws);
    const Eigen::MatrixXd H = cp::to_dense(g.hessian_pattern(), h, true);
    const auto& c = a.classified[id];
    for (int s = 1; s <= 10; ++s)
      for (int e = s; e <= 10; ++e) {
        std::vector<int> list;
        for (int t = s; t <= e; ++t) list.push_back(t);
        // A rejected solution (some agent's block not positive definite) is in no SOL_S.
        const bool pd =
            c.agents_pass() && cc::min_eigenvalue_on_stages(H, stages, list) > c.verdict.threshold;
        EXPECT_EQ(pd, e <= c.contiguous_end[static_cast<size_t>(s)])
            << "solution " << id << " [" << s << "," << e << "]";
      }
  }
}

TEST(Multistart, SeedSequenceGivesStdSeedSeqsWords) {
  // Every output length (the standard's t switches at 7, 39, 68 and 623) and seed counts around
  // it (m = max(s + 1, n)), word for word, and the engine the starts are drawn from.
  std::mt19937 pick(5);
  for (const std::size_t n : {1, 2, 3, 6, 7, 8, 38, 39, 40, 67, 68, 100, 622, 623, 624, 700}) {
    for (const std::size_t count : {0, 1, 4, 9}) {
      std::vector<std::uint32_t> seeds(count);
      for (auto& w : seeds) w = static_cast<std::uint32_t>(pick());
      std::seed_seq expected_seq(seeds.begin(), seeds.end());
      coordkit::solvers::SeedSequence seq({});
      if (count == 1) seq = coordkit::solvers::SeedSequence({seeds[0]});
      if (count == 4)
        seq = coordkit::solvers::SeedSequence({seeds[0], seeds[1], seeds[2], seeds[3]});
      if (count == 9)
        seq = coordkit::solvers::SeedSequence({seeds[0], seeds[1], seeds[2], seeds[3], seeds[4],
                                               seeds[5], seeds[6], seeds[7], seeds[8]});
      std::vector<std::uint32_t> got(n), want(n);
      seq.generate(got.begin(), got.end());
      expected_seq.generate(want.begin(), want.end());
      EXPECT_EQ(got, want) << "n = " << n << ", " << count << " seeds";
    }
  }
  coordkit::solvers::SeedSequence seq{7u, 0u, 12u, 0x636f6f72u};
  std::seed_seq expected_seq{7u, 0u, 12u, 0x636f6f72u};
  std::mt19937_64 a(seq), b(expected_seq);
  for (int k = 0; k < 1000; ++k) ASSERT_EQ(a(), b());
}

TEST(Multistart, SeedSequencesInLanesGiveEachSequencesWords) {
  // Sixteen sequences at once (as the multistart seeds them), word for word what each gives alone,
  // at the lengths where the standard's t switches and the engine's 624; seed lists of 0, 4 and 9
  // words.
  std::mt19937 pick(11);
  for (const std::size_t n : {1, 6, 7, 39, 68, 623, 624, 700}) {
    for (const std::size_t count : {0, 4, 9}) {
      std::vector<coordkit::solvers::SeedSequence> seqs;
      for (int l = 0; l < 16; ++l) {
        std::vector<std::uint32_t> w(count);
        for (auto& x : w) x = static_cast<std::uint32_t>(pick());
        seqs.push_back(count == 0   ? coordkit::solvers::SeedSequence({})
                       : count == 4 ? coordkit::solvers::SeedSequence({w[0], w[1], w[2], w[3]})
                                    : coordkit::solvers::SeedSequence(
                                          {w[0], w[1], w[2], w[3], w[4], w[5], w[6], w[7], w[8]}));
      }
      std::array<const coordkit::solvers::SeedSequence*, 16> lanes;
      for (int l = 0; l < 16; ++l) lanes[l] = &seqs[l];
      std::vector<std::uint32_t> words(16 * n);
      coordkit::solvers::SeedSequence::generate_lanes<16>(lanes.data(), words.data(), n);
      for (int l = 0; l < 16; ++l) {
        std::vector<std::uint32_t> alone(n);
        seqs[l].generate(alone.begin(), alone.end());
        for (std::size_t k = 0; k < n; ++k)
          ASSERT_EQ(words[k * 16 + l], alone[k])
              << "n " << n << " seeds " << count << " lane " << l;
      }
    }
  }
}

TEST(Multistart, StartsDrawnInBatchesAreTheStartsDrawnOneByOne) {
  for (const char* file : {"paper/dynamic_T10.yaml", "robots/swap_2d.yaml"}) {
    const auto g = coordkit::test::compile_data(file);
    coordkit::solvers::MultistartSettings s;
    s.seed = 0x1234567890abcdefULL;
    s.distribution.multiplier_scale = 0.5;
    const coordkit::solvers::StartSampler sampler(g, s);
    std::vector<int> indices{5, 0, 1, 2, 3, 4, 6, 7, 8, 9, 10, 1000, 12};  // 16 + 3 below
    for (int i = 13; i < 19; ++i) indices.push_back(i);
    const auto batch = sampler.points(indices);
    ASSERT_EQ(batch.size(), indices.size());
    for (size_t j = 0; j < indices.size(); ++j)
      EXPECT_EQ(batch[j], sampler.point(indices[j])) << file << " start " << indices[j];
    EXPECT_NE(batch[0], batch[1]);
  }
}

TEST(Multistart, MersenneTwisterDrawsStdMt19937_64sNumbers) {
  // Across the first block's lazy words (0..155), the rest of the block at once (156..311) and
  // later full regenerations, for seed sequences of several lengths; and the distributions the
  // starts are drawn with give the same doubles.
  for (const std::uint32_t i : {0u, 1u, 17u, 1999u, 0xffffffffu}) {
    std::seed_seq want_seq{7u, 3u, i, 0x636f6f72u};
    coordkit::solvers::SeedSequence got_seq{7u, 3u, i, 0x636f6f72u};
    std::mt19937_64 want(want_seq);
    coordkit::solvers::MersenneTwister64 got(got_seq);
    for (int k = 0; k < 1000; ++k) ASSERT_EQ(got(), want()) << "draw " << k << ", start " << i;
  }
  std::seed_seq a_seq{42u}, b_seq{42u};
  std::mt19937_64 want(a_seq);
  coordkit::solvers::MersenneTwister64 got(b_seq);
  std::normal_distribution<double> n1(0.0, 1.0), n2(0.0, 1.0);
  std::uniform_real_distribution<double> u1(-1.0, 1.0), u2(-1.0, 1.0);
  for (int k = 0; k < 400; ++k) {
    ASSERT_EQ(n1(got), n2(want)) << "normal " << k;
    ASSERT_EQ(u1(got), u2(want)) << "uniform " << k;
  }
}

TEST(Multistart, StartsFollowTheDistributionAndItsOverrides) {
  const auto g = coordkit::test::compile_data("paper/dynamic_T6.yaml");
  coordkit::solvers::MultistartSettings s;
  s.distribution.kind = coordkit::solvers::StartDistribution::Kind::Uniform;
  s.distribution.scale = 0.25;
  s.distribution.overrides = {{"b.u", 2.0}, {"a.u[3]", 0.0}};
  double max_a = 0, max_b = 0;
  const coordkit::solvers::StartSampler sampler(g, s);  // what the multistart draws from
  for (int i = 0; i < 200; ++i) {
    const Eigen::VectorXd z = coordkit::solvers::start_point(g, s, i);
    EXPECT_EQ(z, coordkit::solvers::start_point(g, s, i));  // a pure function of (seed, i)
    EXPECT_EQ(z, sampler.point(i));
    for (size_t v = 0; v < g.num_variables(); ++v) {
      const auto& info = g.variables()[v];
      if (info.agent == 0 && info.stage == 3) {
        EXPECT_EQ(z(static_cast<long>(v)), 0.0);
      }
      (info.agent == 0 ? max_a : max_b) =
          std::max(info.agent == 0 ? max_a : max_b, std::abs(z(static_cast<long>(v))));
    }
  }
  EXPECT_LE(max_a, 0.25);
  EXPECT_GT(max_a, 0.2);
  EXPECT_LE(max_b, 2.0);
  EXPECT_GT(max_b, 1.5);
}

TEST(Loader, ScaleOverridesNameRealVariables) {
  const std::string base =
      "agents:\n  - {name: a, controls: [u]}\nhorizon: 3\nobjective: [{expr: "
      "\"a.u^2\"}]\nanalysis:\n";
  const cp::Game ok =
      cp::load_game_from_string(base + "  scale_overrides: {a.u: 0.5, \"a.u[2]\": 0}\n", "f.yaml");
  ASSERT_EQ(ok.analysis.scale_overrides.size(), 2u);
  EXPECT_EQ(ok.analysis.scale_overrides[1].first, "a.u[2]");
  try {
    cp::load_game_from_string(base + "  scale_overrides: {\"a.u[9]\": 1}\n", "f.yaml");
    FAIL();
  } catch (const cp::InputError& e) {
    EXPECT_EQ(e.line(), 6);
    EXPECT_NE(e.message().find("stage 9 is outside the horizon"), std::string::npos) << e.what();
  }
}

TEST(Classification, SlidingWindowSweepMatchesBruteForceOnRandomMatrices) {
  std::mt19937_64 rng(77);
  std::normal_distribution<double> nd(0, 1);
  int positive = 0, negative = 0;
  for (int trial = 0; trial < 40; ++trial) {
    const int T = 12, per = 1 + trial % 3, n = T * per;
    // A positive diagonal with random couplings: definiteness fails on some intervals only.
    Eigen::MatrixXd A(n, n);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) A(i, j) = 0.35 * nd(rng);
    Eigen::MatrixXd H = 0.5 * (A + A.transpose());
    H.diagonal().array() += 1.0;
    cc::StageVariables stages(T + 1);
    for (int v = 0; v < n; ++v) stages[static_cast<size_t>(v % T) + 1].push_back(v);
    const double threshold = 1e-8;
    const auto end = cc::contiguous_coordination(H, stages, threshold);
    for (int s = 1; s <= T; ++s)
      for (int e = s; e <= T; ++e) {
        std::vector<int> list;
        for (int t = s; t <= e; ++t) list.push_back(t);
        const bool pd = cc::min_eigenvalue_on_stages(H, stages, list) > threshold;
        (pd ? positive : negative)++;
        EXPECT_EQ(pd, e <= end[static_cast<size_t>(s)])
            << "trial " << trial << " [" << s << ", " << e << "]";
      }
  }
  EXPECT_GT(positive, 100);  // both outcomes occur, so the comparison means something
  EXPECT_GT(negative, 100);
}

TEST(Formulations, SubstitutedAndConstrainedGiveTheSameSolutionsVerdictsAndP) {
  const cp::Game game = cp::load_game(coordkit::test::data_path("paper/dynamic_T6.yaml"));
  cp::CompileOptions constrained;
  constrained.formulation = cp::Formulation::Constrained;
  const auto gs = cp::compile(game), gc = cp::compile(game, constrained);
  const auto as = analyse(gs, 1000), ac = analyse(gc, 1000);
  ASSERT_EQ(as.multistart.solutions.size(), ac.multistart.solutions.size());
  // Match by the controls (the constrained form also has the states as variables).
  std::vector<int> controls;
  for (size_t v = 0; v < gc.num_variables(); ++v)
    if (gc.variables()[v].kind == cp::VariableInfo::Kind::Control)
      controls.push_back(static_cast<int>(v));
  ASSERT_EQ(controls.size(), gs.num_variables());
  for (size_t i = 0; i < as.multistart.solutions.size(); ++i) {
    const Eigen::VectorXd& u = as.multistart.solutions[i].z;
    int match = -1;
    for (size_t k = 0; k < ac.multistart.solutions.size(); ++k) {
      double d = 0;
      for (size_t c = 0; c < controls.size(); ++c)
        d = std::max(d,
                     std::abs(ac.multistart.solutions[k].z(controls[c]) - u(static_cast<long>(c))));
      if (d < 1e-7) match = static_cast<int>(k);
    }
    ASSERT_GE(match, 0) << "solution " << i << " (cost " << as.multistart.solutions[i].team_cost
                        << ")";
    const auto& a = as.classified[i];
    const auto& b = ac.classified[static_cast<size_t>(match)];
    EXPECT_NEAR(as.multistart.solutions[i].team_cost,
                ac.multistart.solutions[static_cast<size_t>(match)].team_cost, 1e-10);
    EXPECT_EQ(a.verdict.solution_class, b.verdict.solution_class) << "solution " << i;
    EXPECT_EQ(a.maximal_sets, b.maximal_sets) << "solution " << i;
    EXPECT_TRUE(b.on_subspace);
    EXPECT_EQ(b.active.equalities.size(), gc.num_constraints());
  }
  for (size_t k = 0; k < as.intervals.size(); ++k)
    EXPECT_NEAR(as.intervals[k].p, ac.intervals[k].p, 1e-10);
}

TEST(CriticalCone, SaddleOfTheObjectiveIsAMinimumOnceAConstraintIsActive) {
  // f = a.x^2 - b.y^2 + b.y with b.y >= 0: unconstrained the Hessian is indefinite; at (0, 0) the
  // constraint is strongly active (multiplier 1) and the critical cone {d_y = 0} sees only +2.
  cp::Game g;
  g.add_agent("a").add_control("x");
  g.add_agent("b").add_control("y");
  g.add_team_term(cp::parse_expression("a.x^2 - b.y^2 + b.y"));
  g.add_constraint("floor", cp::parse_comparison("b.y >= 0"));
  const auto cg = cp::compile(g);
  ci::AnalysisSettings s;
  const Eigen::Vector3d z(0, 0, 1);  // x, y and the multiplier of `floor`
  const auto c = ci::classify_solution(cg, z, s);
  EXPECT_EQ(c.active.strongly_active.size(), 1u);
  EXPECT_FALSE(c.active.degenerate());
  EXPECT_EQ(c.verdict.solution_class, cc::SolutionClass::Coordinated);
  EXPECT_NEAR(c.verdict.full.min_eigenvalue, 2.0, 1e-12);
  // Without the constraint the same point is a saddle: rejected (b's block is -2).
  cp::Game free = g;
  free.constraints.clear();
  const auto c2 = ci::classify_solution(cp::compile(free), Eigen::Vector2d(0, 0), s);
  EXPECT_EQ(c2.verdict.solution_class, cc::SolutionClass::Rejected);
  // And the MCP finds that point with its multiplier from a random start.
  const auto a = ci::run_analysis(cg, [] {
    ci::AnalysisSettings t;
    t.multistart.starts = 20;
    t.multistart.distribution.multiplier_scale =
        1.0;  // from multipliers 0 every start ends at y = 0.5
    return t;
  }());
  ASSERT_GE(a.multistart.solutions.size(), 1u);
  bool found = false;
  for (const auto& sol : a.multistart.solutions)
    found |= sol.z.norm() > 0 && std::abs(sol.z(2) - 1.0) < 1e-9 && sol.z.head(2).norm() < 1e-9;
  EXPECT_TRUE(found);
}

TEST(Multistart, FailedStartsAreRestartedWithOtherSettings) {
  const auto g = coordkit::test::compile_data("robots/swap_2d.yaml");
  coordkit::solvers::MultistartSettings s;
  s.starts = 40;
  s.seed = 7;
  s.restart_on_failure = false;
  s.interior_point_rescue = false;
  const auto plain = coordkit::solvers::run_multistart(g, s);
  s.restart_on_failure = true;
  const auto restarted = coordkit::solvers::run_multistart(g, s);
  EXPECT_EQ(plain.rescued_by_restart, 0);
  EXPECT_GT(restarted.rescued_by_restart, 0);
  EXPECT_EQ(restarted.converged, plain.converged + restarted.rescued_by_restart);
  for (const auto& sol : restarted.solutions) EXPECT_LE(sol.solve.natural_residual, 1e-10);
  // With the interior-point rescue on top, every start of this team game converges, to the
  // solutions Newton finds (the rescue ends with Newton on the same MCP).
  s.interior_point_rescue = true;
  const auto rescued = coordkit::solvers::run_multistart(g, s);
  EXPECT_GE(rescued.converged, restarted.converged);
  EXPECT_EQ(rescued.converged, s.starts);
  for (const auto& sol : rescued.solutions) EXPECT_LE(sol.solve.natural_residual, 1e-10);
}

TEST(CompiledGame, FollowDynamicsInOnePassIsTheStageByStageRollout) {
  // The reference: per stage, evaluate every constraint and move each stage-(t+1) state by its
  // dynamics residual, clamped into its bounds (O(T) evaluations of O(T) each). The compiled
  // roll-out must give the same numbers to the bit, on linear dynamics and on the unicycles'
  // cos/sin dynamics with a bounded speed (controls drawn large so that the clamp acts).
  for (const char* file : {"robots/swap_2d.yaml", "robots/doorway_unicycles.yaml"}) {
    const auto g = coordkit::test::compile_data(file);
    ASSERT_EQ(g.formulation(), cp::Formulation::Constrained);
    std::vector<double> x = coordkit::test::random_point(g.num_variables(), 17, 3.0);
    std::vector<double> reference = x;
    auto ws = g.make_workspace();
    std::vector<double> f(g.num_objectives()), c(g.num_constraints());
    int clamped = 0;
    for (int t = 1; t <= g.horizon(); ++t) {
      g.evaluate(reference, f, c, ws);
      for (size_t j = 0; j < c.size(); ++j) {
        const auto& con = g.constraints()[j];
        if (con.origin != cp::ConstraintOrigin::Dynamics || con.stage != t) continue;
        for (size_t v = 0; v < g.num_variables(); ++v) {
          const auto& info = g.variables()[v];
          // The state this dynamics row defines: its label is "dynamics a.s[t+1]".
          if (info.kind != cp::VariableInfo::Kind::State || info.stage != t + 1 ||
              con.label != "dynamics " + info.label)
            continue;
          const double moved = reference[v] - c[j];
          reference[v] = std::clamp(moved, info.bounds.lower, info.bounds.upper);
          clamped += reference[v] != moved ? 1 : 0;
        }
      }
    }
    g.follow_dynamics(x, ws);
    EXPECT_EQ(x, reference) << file;
    if (std::string(file).find("doorway") != std::string::npos) {
      EXPECT_GT(clamped, 0);
    }
  }
}

TEST(Multistart, ConstrainedStartsFollowTheDynamics) {
  // The states of a random start are simulated from its random controls: every dynamics
  // constraint holds at the start; with start_states random they do not.
  const auto g = coordkit::test::compile_data("robots/swap_2d.yaml");
  ASSERT_EQ(g.formulation(), cp::Formulation::Constrained);
  auto ws = g.make_workspace();
  std::vector<double> f(g.num_objectives()), c(g.num_constraints());
  for (const bool follow : {true, false}) {
    coordkit::solvers::MultistartSettings s;
    s.distribution.states_follow_dynamics = follow;
    const Eigen::VectorXd z = coordkit::solvers::start_point(g, s, 3);
    const std::vector<double> x(z.data(), z.data() + g.num_variables());
    g.evaluate(x, f, c, ws);
    double worst = 0;
    for (size_t j = 0; j < c.size(); ++j)
      if (g.constraints()[j].origin == cp::ConstraintOrigin::Dynamics)
        worst = std::max(worst, std::abs(c[j]));
    if (follow)
      EXPECT_LT(worst, 1e-12);
    else
      EXPECT_GT(worst, 0.1);
  }
}
