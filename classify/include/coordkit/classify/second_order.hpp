#pragma once
// Second-order classification of a first-order solution of an unconstrained game (the paper's
// Section 3-4): with H the Hessian of the team objective at the solution,
//   coordinated    H positive definite,
//   uncoordinated  every agent's diagonal block H[x_i, x_i] positive definite, H not,
//   rejected       some agent's block not positive definite,
// and coordination on a set S of stages: the agent blocks positive definite and the sub-block of
// H on the variables of the stages in S positive definite (eqs. set_Hessian, ind_hessian).
//
// "Positive definite" means: smallest eigenvalue > relative_tolerance * max(1, |H|_2), one
// threshold for every block of a solution, so the verdicts are consistent with each other
// (a principal sub-block of a positive definite matrix is positive definite).
#include <Eigen/Dense>
#include <cstdint>
#include <string>
#include <vector>

namespace coordkit::classify {

enum class SolutionClass { Coordinated, Uncoordinated, Rejected };
const char* to_string(SolutionClass c);

struct SecondOrderSettings {
  double relative_tolerance = 1e-8;
  std::string validate() const;
};

struct BlockEvidence {
  double min_eigenvalue = 0.0;
  bool positive_definite = false;
};

struct JointVerdict {
  SolutionClass solution_class = SolutionClass::Rejected;
  double threshold = 0.0;             // the eigenvalue threshold used for every block
  BlockEvidence full;                 // the whole Hessian
  std::vector<BlockEvidence> agents;  // each agent's diagonal block
};

// `agent_variables[i]`: the indices of agent i's variables in H.
JointVerdict classify_joint(const Eigen::MatrixXd& H,
                            const std::vector<std::vector<int>>& agent_variables,
                            const SecondOrderSettings& s = {});

// The variables of each stage 1..T (index 0 unused): stage_variables[t] lists indices into H.
using StageVariables = std::vector<std::vector<int>>;

// For every start s = 1..T, the largest end e >= s such that H on the stages [s, e] is positive
// definite (s - 1 when not even [s, s] is). One Cholesky factorisation of H - threshold I on a
// sliding window [s, e]: stages are appended at the end while it stays positive definite and
// dropped from the front by rank updates, O(T) block operations in all; exact because positive
// definiteness on [s, e] implies it on every sub-interval.
std::vector<int> contiguous_coordination(const Eigen::MatrixXd& H, const StageVariables& stages,
                                         double threshold);

// For every nonempty subset of 1..T (bit t-1 of the mask is stage t; T <= 16): H on its stages
// positive definite. A subset one of whose one-smaller subsets fails is not factored.
std::vector<bool> subset_coordination(const Eigen::MatrixXd& H, const StageVariables& stages,
                                      double threshold);

// Smallest eigenvalue of H on the variables of the given stages.
double min_eigenvalue_on_stages(const Eigen::MatrixXd& H, const StageVariables& stages,
                                const std::vector<int>& stage_list);

}  // namespace coordkit::classify
