#pragma once
// Interval tests on the critical cone in O(1) stage blocks each, for problems whose variables
// carry stages and whose Hessian and constraint rows couple only neighbouring stages (a
// trajectory: the dynamics link stage t to t + 1).
//
// The test on a set of stages S = [s, e] asks whether H - tau I is positive definite on null(C)
// over the directions that move every state and the controls of S. The sparse route (cone.hpp)
// answers it from the inertia of the regularised KKT matrix, which has exactly m negative pivots
// iff M = H - tau I + C'C / delta is positive definite; restricting the directions to S keeps a
// principal submatrix of M. Ordered by stage, M is block tridiagonal, so the test is a block
// Cholesky factorisation in which the stages outside S lose their controls:
//   - the stages before s and after e hold states only: their eliminations are one forward and
//     one backward recursion, computed once (prefix and suffix Schur complements);
//   - the stages of S are summarised by segments that keep their two end blocks, grown one stage
//     at a time; a window sliding to the right (both ends nondecreasing, as in the contiguous
//     sweep) is served by a front of segments [i, mid] grown to the left and a back of segments
//     [mid + 1, j] grown to the right, rebuilt only when s passes mid (the two-stack queue), so
//     each test costs amortised O(1) blocks and a sweep over T stages O(T).
// A failed Cholesky step anywhere is a principal submatrix of M_S that is not positive definite,
// so M_S is not: every answer is exact in exact arithmetic, whatever the elimination order.
#include <Eigen/Dense>
#include <Eigen/SparseCore>
#include <optional>
#include <vector>

namespace coordkit::classify {

// Each variable's stage (1..stages) and whether it is a control (moves only when its stage is in
// S; every other variable always moves).
struct StageLayout {
  int stages = 0;
  std::vector<int> stage;
  std::vector<char> control;
};

class StagedIntervalTest {
 public:
  // H (n x n, both triangles); C the rows of one or more matrices over the same n coordinates,
  // each scaled to unit length here as on the sparse route. nullopt when an entry of H or a row
  // of C spans stages more than one apart, or a stage is out of range.
  static std::optional<StagedIntervalTest> build(
      const Eigen::SparseMatrix<double>& H,
      const std::vector<const Eigen::SparseMatrix<double>*>& C, double tau, double delta,
      const StageLayout& layout);

  // Is H - tau I + C'C / delta positive definite on the states and the controls of stages
  // s..e (1 <= s <= e < stages)? Amortised O(1) blocks when successive calls have nondecreasing
  // s and e; any other order is answered too, with a rebuild.
  bool positive_definite(int s, int e);

 private:
  using Matrix = Eigen::MatrixXd;
  // A segment [a, b] of stages with their controls, its interior eliminated: the Schur
  // complement on block a (and block b when b > a, after a's rows).
  struct Ends {
    int a = 0, b = 0;
    Matrix S;
    bool ok = true;
  };
  // A Schur complement onto one block and whether every elimination behind it succeeded.
  struct Reduced {
    Matrix S;
    bool ok = true;
  };

  StagedIntervalTest() = default;
  Eigen::Index dim(int k, bool in) const;
  Matrix diag(int k, bool in) const;
  Matrix coupling(int k, bool in_k, bool in_next) const;  // rows: block k + 1, columns: block k
  Ends single(int k) const;
  Ends extend_right(const Ends& e) const;
  Ends extend_left(const Ends& e) const;
  Reduced front_of(const Ends& e) const;  // onto block e.b, the stages before e.a eliminated
  Reduced back_of(const Ends& e) const;   // onto block e.a, the stages after e.b eliminated
  void rebuild(int s, int e);

  int stages_ = 0;
  std::vector<Eigen::Index> states_;  // per stage (1-based): the leading states_ rows of a block
  std::vector<Matrix> diag_;          // per stage: the block of M, states first
  std::vector<Matrix> coupling_;      // per stage k: M's block (k + 1, k)
  std::vector<Matrix> prefix_, suffix_;
  std::vector<char> prefix_ok_, suffix_ok_;
  // The sliding window: front_[i] for i in [lo_, mid_], back_[j] for j in (mid_, top_].
  int lo_ = 0, mid_ = 0, top_ = 0;
  std::vector<Reduced> front_, back_;
  Ends back_ends_;
};

}  // namespace coordkit::classify
