// Local infeasibility certificates (solvers/infeasibility.hpp): on constraints no point can meet,
// the violation's positive local minimum is found with its closed-form value; on feasible
// constraints the descent reaches zero violation and certifies nothing.
#include <gtest/gtest.h>

#include "coordkit/problems/loader.hpp"
#include "coordkit/solvers/infeasibility.hpp"
#include "coordkit/solvers/multistart.hpp"
#include "test_support.hpp"

namespace cp = coordkit::problems;
namespace cs = coordkit::solvers;

TEST(Infeasibility, ContradictoryConstraintsAreCertifiedWithTheirLeastViolation) {
  const auto g = cp::compile(
      cp::load_game(std::string(COORDKIT_TEST_INPUTS) + "/hostile/infeasible_constraints.yaml"));
  cs::MultistartSettings s;
  for (int i = 0; i < 10; ++i) {
    const auto z0 = cs::start_point(g, s, i);
    const auto t =
        cs::local_infeasibility(g, z0.head(static_cast<Eigen::Index>(g.num_variables())));
    EXPECT_TRUE(t.locally_infeasible) << "start " << i;
    // (d^2 - 1) and (0.25 - d^2) violated alike at the least violation: d^2 = 0.625.
    EXPECT_NEAR(t.max_violation, 0.375, 1e-6) << "start " << i;
    EXPECT_LE(t.stationarity, 1e-6);
    EXPECT_TRUE(t.worst == "apart[4]" || t.worst == "close[4]") << t.worst;
  }
}

TEST(Infeasibility, FeasibleConstraintsAreNeverCertified) {
  for (const char* file : {"robots/swap_2d.yaml", "robots/intersection.yaml", "gnep/harker.yaml"}) {
    SCOPED_TRACE(file);
    const auto g = cp::compile(cp::load_game(coordkit::test::data_path(file)));
    cs::MultistartSettings s;
    s.distribution.scale = 5.0;  // far from feasible
    int feasible = 0;
    for (int i = 0; i < 8; ++i) {
      const auto z0 = cs::start_point(g, s, i);
      const auto t =
          cs::local_infeasibility(g, z0.head(static_cast<Eigen::Index>(g.num_variables())));
      EXPECT_FALSE(t.locally_infeasible) << "start " << i << ": violation " << t.max_violation;
      feasible += t.max_violation < cs::kInfeasibleViolation ? 1 : 0;
    }
    // The descent itself works: most starts reach a feasible point within its iterations.
    EXPECT_GE(feasible, 6);
  }
}
