// One compiled game evaluated from many threads gives bit-identical results.
#include <gtest/gtest.h>

#include <cstring>
#include <thread>

#include "coordkit/problems/compiled_game.hpp"
#include "coordkit/problems/loader.hpp"
#include "test_support.hpp"

namespace cp = coordkit::problems;

namespace {
std::vector<double> everything(const cp::CompiledGame& g, const std::vector<double>& x,
                               const std::vector<double>& y, cp::CompiledGame::Workspace& ws) {
  std::vector<double> f(g.num_objectives()), c(g.num_constraints()), gv(g.gradient_pattern().nnz()),
      jv(g.jacobian_pattern().nnz()), hv(g.hessian_pattern().nnz());
  g.evaluate(x, f, c, ws);
  g.first_derivatives(x, gv, jv, ws);
  g.lagrangian_hessian(0, x, y, hv, ws);
  std::vector<double> out = f;
  for (const auto* v : {&c, &gv, &jv, &hv}) out.insert(out.end(), v->begin(), v->end());
  return out;
}
}  // namespace

TEST(ThreadSafety, ManyThreadsGiveBitIdenticalResults) {
  for (const char* file : {"paper/dynamic_T10.yaml", "robots/swap_2d.yaml"}) {
    SCOPED_TRACE(file);
    const cp::CompiledGame g = cp::compile(cp::load_game(coordkit::test::data_path(file)));
    std::vector<std::vector<double>> points, mults, expected;
    for (unsigned s = 0; s < 16; ++s) {
      points.push_back(coordkit::test::random_point(g.num_variables(), s));
      mults.push_back(coordkit::test::random_point(g.num_constraints(), s + 50));
      auto ws = g.make_workspace();
      expected.push_back(everything(g, points.back(), mults.back(), ws));
    }
    std::vector<int> mismatches(8, 0);
    std::vector<std::thread> threads;
    for (int t = 0; t < 8; ++t) {
      threads.emplace_back([&, t] {
        auto ws = g.make_workspace();
        for (int rep = 0; rep < 200; ++rep) {
          const size_t k = static_cast<size_t>((rep * 7 + t) % 16);
          const auto got = everything(g, points[k], mults[k], ws);
          if (got.size() != expected[k].size() ||
              std::memcmp(got.data(), expected[k].data(), got.size() * sizeof(double)) != 0)
            ++mismatches[static_cast<size_t>(t)];
        }
      });
    }
    for (auto& th : threads) th.join();
    for (int m : mismatches) EXPECT_EQ(m, 0);
  }
}
