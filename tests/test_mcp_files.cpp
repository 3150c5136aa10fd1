// `kind: mcp` problem files: loading, errors with their columns, exact Jacobians, solving.
#include <gtest/gtest.h>

#include <cmath>

#include "coordkit/problems/loader.hpp"
#include "coordkit/solvers/game_mcp.hpp"
#include "coordkit/solvers/model_mcp.hpp"
#include "test_support.hpp"

namespace cp = coordkit::problems;
namespace cs = coordkit::solvers;

TEST(McpFiles, KojimaShindoFileGivesBothSolutionsAndMatchesTheGameForm) {
  const auto model = cp::load_mcp(coordkit::test::data_path("mcp/kojima_shindo_mcp.yaml"));
  EXPECT_EQ(cp::problem_kind(coordkit::test::data_path("mcp/kojima_shindo_mcp.yaml")), "mcp");
  EXPECT_EQ(cp::problem_kind(coordkit::test::data_path("mcp/kojima_shindo.yaml")), "game");
  const auto m = cp::compile(model);
  cs::McpSearchSettings s;
  s.starts = 50;
  const auto r = cs::search_mcp(m, s);
  ASSERT_EQ(r.solutions.size(), 2u);
  for (const auto& sol : r.solutions) EXPECT_LE(sol.solve.natural_residual, 1e-10);
  // The same F as the game formulation in data/mcp/kojima_shindo.yaml, at random points.
  const auto game = coordkit::test::compile_data("mcp/kojima_shindo.yaml");
  cs::ModelMcp a(m);
  cs::GameMcp b(game);
  for (unsigned seed : {1u, 2u, 3u}) {
    const auto x = coordkit::test::random_point(4, seed, 2.0);
    const Eigen::VectorXd z = Eigen::Map<const Eigen::VectorXd>(x.data(), 4);
    Eigen::VectorXd Fa, Fb;
    a.evaluate(z, Fa);
    b.evaluate(z, Fb);
    EXPECT_LT((Fa - Fb).lpNorm<Eigen::Infinity>(), 1e-12);
  }
}

TEST(McpFiles, JacobianMatchesFiniteDifferences) {
  const auto m = cp::compile(cp::load_mcp_from_string(
      "kind: mcp\nvariables:\n  x: {lower: -1, upper: 2, F: \"exp(x) * y - sin(y)\"}\n"
      "  y: {F: \"x^3 + atan2(y, 2) + k\"}\nparameters: {k: 0.5}\n",
      "f.yaml"));
  cs::ModelMcp mcp(m);
  const Eigen::Vector2d z(0.3, -0.7);
  Eigen::SparseMatrix<double> J = mcp.jacobian_pattern();
  mcp.jacobian(z, J);
  const Eigen::MatrixXd D(J);
  const double h = 1e-6;
  for (int c = 0; c < 2; ++c) {
    Eigen::Vector2d zp = z, zm = z;
    zp(c) += h;
    zm(c) -= h;
    Eigen::VectorXd Fp, Fm;
    mcp.evaluate(zp, Fp);
    mcp.evaluate(zm, Fm);
    EXPECT_LT(((Fp - Fm) / (2 * h) - D.col(c)).lpNorm<Eigen::Infinity>(), 1e-8);
  }
  EXPECT_EQ(mcp.lower()(0), -1.0);
  EXPECT_EQ(mcp.upper()(0), 2.0);
}

TEST(McpFiles, ErrorsNameTheirLineAndColumn) {
  auto error_of = [](const std::string& text) -> std::pair<std::string, int> {
    try {
      cp::compile(cp::load_mcp_from_string(text, "f.yaml"));
    } catch (const cp::InputError& e) {
      return {e.message(), e.column()};
    }
    return {"no error", 0};
  };
  auto [m1, c1] = error_of("kind: mcp\nvariables:\n  x: {lower: 0, F: \"x + y\"}\n");
  EXPECT_NE(m1.find("unknown name 'y'"), std::string::npos) << m1;
  EXPECT_EQ(c1, 25);
  const std::string m2 = error_of("kind: mcp\nvariables:\n  x: {lower: 0}\n").first;
  EXPECT_NE(m2.find("missing key 'F'"), std::string::npos) << m2;
  const std::string m3 = error_of("kind: mcp\nvariables:\n  x: {F: \"a.x\"}\n").first;
  EXPECT_NE(m3.find("no stages or agents"), std::string::npos) << m3;
  const std::string m4 = error_of("kind: mcp\nvariables:\n  x: {F: \"x\", G: 1}\n").first;
  EXPECT_NE(m4.find("unknown key 'G'"), std::string::npos) << m4;
  const std::string m5 = error_of("kind: game\nvariables:\n  x: {F: \"x\"}\n").first;
  EXPECT_NE(m5.find("expected 'kind: mcp'"), std::string::npos) << m5;
}
