#pragma once
// Helpers shared by the tests: data paths, seeded random points, finite differences.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <Eigen/SparseCore>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "coordkit/problems/compiled_game.hpp"
#include "coordkit/problems/loader.hpp"

// COORDKIT_SANITIZED: built with ASan or TSan, whose shadow memory needs more address space than
// a test's limit (GCC defines __SANITIZE_*, clang answers __has_feature).
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define COORDKIT_SANITIZED 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
#define COORDKIT_SANITIZED 1
#endif
#endif

#ifndef COORDKIT_DATA_DIR
#error "COORDKIT_DATA_DIR must be defined by the build"
#endif

namespace coordkit::test {

inline std::string data_path(const std::string& relative) {
  return std::string(COORDKIT_DATA_DIR) + "/" + relative;
}

// A problem file of data/, loaded and compiled with its own settings.
inline problems::CompiledGame compile_data(const std::string& relative) {
  return problems::compile(problems::load_game(data_path(relative)));
}

inline std::vector<double> random_point(size_t n, unsigned seed, double scale = 1.0) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-scale, scale);
  std::vector<double> x(n);
  for (auto& v : x) v = u(rng);
  return x;
}

// Central differences with step h have truncation error O(h^2 f''') and rounding error
// O(eps |f| / h); the tolerance allows both with room for third derivatives up to ~1e3.
inline double fd_tolerance(double h, double scale) {
  const double eps = std::numeric_limits<double>::epsilon();
  return 1e3 * (h * h + eps / h) * std::max(1.0, scale);
}

// Every column of an MCP's Jacobian at z against central differences of F (step 1e-6).
template <class Mcp>
void expect_jacobian_matches_differences(const Mcp& mcp, const Eigen::VectorXd& z,
                                         double tolerance = 1e-6) {
  Eigen::SparseMatrix<double> J = mcp.jacobian_pattern();
  mcp.jacobian(z, J);
  const Eigen::MatrixXd D(J);
  const double h = 1e-6;
  for (int c = 0; c < mcp.dimension(); ++c) {
    Eigen::VectorXd zp = z, zm = z, Fp, Fm;
    zp(c) += h;
    zm(c) -= h;
    mcp.evaluate(zp, Fp);
    mcp.evaluate(zm, Fm);
    const Eigen::VectorXd fd = (Fp - Fm) / (2 * h);
    ASSERT_LT((fd - D.col(c)).lpNorm<Eigen::Infinity>(), tolerance) << "column " << c;
  }
}

// A shell command line's output and exit: `exited` false when a signal ended it.
struct ShellRun {
  bool exited = false;
  int exit_code = -1;
  std::string out;
};

inline ShellRun run_shell(const std::string& cmd) {
  ShellRun r;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  std::array<char, 4096> buf;
  size_t got;
  while ((got = fread(buf.data(), 1, buf.size(), p)) > 0) r.out.append(buf.data(), got);
  const int status = pclose(p);
  r.exited = WIFEXITED(status);
  r.exit_code = r.exited ? WEXITSTATUS(status) : -1;
  return r;
}

}  // namespace coordkit::test
