#pragma once
// Positive definiteness of a symmetric H on the polyhedral cone
//   C = { d : A d = 0, B d >= 0 },
// the critical cone at a solution: A holds the gradients of the equalities and of the strongly
// active constraints and bounds (multiplier > 0), B those of the weakly active ones (active,
// multiplier 0). "Positive definite" means d'Hd > tau |d|^2 on C \ {0} for a threshold tau.
//
// Two subspace tests bracket the answer: null([A; B]) (every active constraint as an equality)
// is the necessary side, null(A) (strongly active only) the sufficient side. When they disagree
// the cone is decided exactly while B has at most `max_weak` rows: with D the minimisers of
// d'(H - tau I)d over {A d = 0, B d = e_k}, S = D'(H - tau I)D is the quadratic as a function of
// v = B d, so H is positive definite on C iff it is on null([A; B]) and S is strictly copositive
// (Kaplan's test over the 2^w principal submatrices of S).
//
// Routes for the subspace tests: dense (the eigenvalues of Z'HZ with Z an orthonormal null-space
// basis; the smallest eigenvalue is kept as evidence) or sparse, without a basis, from the
// inertia of the KKT matrix K = [H - tau I, C'; C, -delta I] by a simplicial LDL' (C the m rows
// of the constraints, scaled to unit length): by the Schur complement on the -delta I block, K
// has exactly m negative pivots iff H - tau I + C'C / delta is positive definite, i.e. iff
// H - tau I is positive definite on null(C) up to O(delta |H| / sigma_min(C)^2), whatever the
// rank of C; delta = regularization / max(1, |H|_inf).
#include <Eigen/Dense>
#include <Eigen/SparseCore>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace coordkit::classify {

using SparseMatrix = Eigen::SparseMatrix<double>;

// Staged: the interval sweep of a trajectory problem by the stage recursion
// (staged_intervals.hpp), every other test as Auto. Auto also takes it for the sweep's tests
// beyond dense_limit variables when the problem is banded by stages.
enum class ConeRoute { Auto, Dense, Sparse, Staged };
const char* to_string(ConeRoute r);

enum class ConeAnswer { PositiveDefinite, NotPositiveDefinite, Inconclusive };
const char* to_string(ConeAnswer a);

struct ConeSettings {
  ConeRoute route = ConeRoute::Auto;
  int dense_limit = 400;         // Auto: the dense route up to this many free variables
  double regularization = 1e-8;  // delta of the sparse route, relative to |H|
  int max_weak = 12;             // weakly active constraints decided exactly up to this many
  std::string validate() const;
};

struct SubspaceTest {
  bool positive_definite = false;
  // Dense route only (NaN on the sparse route): the smallest eigenvalue of H on the subspace
  // (+inf when the subspace is {0}) and its dimension (-1).
  double min_eigenvalue = std::numeric_limits<double>::quiet_NaN();
  int dimension = -1;
  // Dense route: a unit eigenvector of the smallest eigenvalue, in the cone's coordinates
  // (empty on the sparse route or when the subspace is {0}).
  Eigen::VectorXd direction;
};

struct ConeDecision {
  ConeAnswer answer = ConeAnswer::Inconclusive;
  ConeRoute route = ConeRoute::Dense;  // the route taken (Dense or Sparse; Staged in the sweep)
  SubspaceTest necessary;              // on null([A; B])
  SubspaceTest sufficient;             // on null(A); the same as `necessary` when B is empty
  std::string reason;                  // why the answer is inconclusive
  bool positive_definite() const { return answer == ConeAnswer::PositiveDefinite; }
};

// H (n x n, both triangles), A and B (rows over the same n coordinates). `control`, when not
// empty, flags the coordinates that are controls (the dense route's null space of A then follows
// the dynamics rows forward from them: null_space.hpp).
struct Cone {
  SparseMatrix H, A, B;
  std::vector<char> control = {};
};

// The directions that move only the coordinates in `keep` (sorted, unique): H's rows and columns
// and A's and B's columns in `keep`; rows of A and B left without a nonzero entry are dropped
// (they no longer restrict anything).
Cone restrict_to(const Cone& c, const std::vector<int>& keep);

// `directions`: the dense route also gives each test's eigenvector (SubspaceTest::direction);
// without it the eigenvalues alone are computed (the same values, to the bit, in a fraction of
// the time: the classification needs the team's direction only).
ConeDecision decide_on_cone(const Cone& c, double threshold, const ConeSettings& s = {},
                            bool directions = true);

// The sparse route's delta for H: `regularization` over max(1, H's largest absolute row sum).
double penalty_delta(const SparseMatrix& H, const ConeSettings& s);

// v'Sv > 0 for every v >= 0, v != 0 (S symmetric, small): false when a principal submatrix has
// a positive eigenvector with eigenvalue <= 0 (Kaplan, 2000). `ambiguous` is set when a
// nonpositive eigenvalue of some submatrix is repeated, where the test on one eigenbasis is not
// conclusive.
bool strictly_copositive(const Eigen::MatrixXd& S, bool* ambiguous = nullptr);

}  // namespace coordkit::classify
