#include "coordkit/classify/second_order.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "coordkit/classify/definiteness.hpp"

namespace coordkit::classify {

const char* to_string(SolutionClass c) {
  switch (c) {
    case SolutionClass::Coordinated:
      return "coordinated";
    case SolutionClass::Uncoordinated:
      return "uncoordinated";
    case SolutionClass::Rejected:
      return "rejected";
  }
  return "?";
}

std::string SecondOrderSettings::validate() const {
  if (!(relative_tolerance > 0 && relative_tolerance < 1))
    return "relative_tolerance = " + std::to_string(relative_tolerance) + " must be in (0, 1)";
  return {};
}

namespace {
Eigen::MatrixXd sub(const Eigen::MatrixXd& H, const std::vector<int>& idx) {
  const auto k = static_cast<Eigen::Index>(idx.size());
  Eigen::MatrixXd S(k, k);
  for (Eigen::Index i = 0; i < k; ++i)
    for (Eigen::Index j = 0; j < k; ++j)
      S(i, j) = H(idx[static_cast<size_t>(i)], idx[static_cast<size_t>(j)]);
  return S;
}

double min_eig(const Eigen::MatrixXd& M) {
  if (M.rows() == 0) return std::numeric_limits<double>::infinity();
  return Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(M, Eigen::EigenvaluesOnly)
      .eigenvalues()
      .minCoeff();
}

std::vector<int> variables_of(const StageVariables& stages, const std::vector<int>& stage_list) {
  std::vector<int> idx;
  for (int t : stage_list)
    idx.insert(idx.end(), stages[static_cast<size_t>(t)].begin(),
               stages[static_cast<size_t>(t)].end());
  return idx;
}
}  // namespace

JointVerdict classify_joint(const Eigen::MatrixXd& H,
                            const std::vector<std::vector<int>>& agent_variables,
                            const SecondOrderSettings& s) {
  JointVerdict v;
  const Eigen::MatrixXd Hs = 0.5 * (H + H.transpose());
  double scale = 1.0;
  if (Hs.rows() > 0) {
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(Hs, Eigen::EigenvaluesOnly);
    scale = std::max(1.0, eig.eigenvalues().cwiseAbs().maxCoeff());
    v.full.min_eigenvalue = eig.eigenvalues().minCoeff();
  }
  v.threshold = s.relative_tolerance * scale;
  v.full.positive_definite = Hs.rows() == 0 || v.full.min_eigenvalue > v.threshold;
  bool agents_pd = true;
  for (const auto& idx : agent_variables) {
    BlockEvidence b;
    b.min_eigenvalue = min_eig(sub(Hs, idx));
    b.positive_definite = idx.empty() || b.min_eigenvalue > v.threshold;
    agents_pd = agents_pd && b.positive_definite;
    v.agents.push_back(b);
  }
  v.solution_class = !agents_pd                 ? SolutionClass::Rejected
                     : v.full.positive_definite ? SolutionClass::Coordinated
                                                : SolutionClass::Uncoordinated;
  return v;
}

std::vector<int> contiguous_coordination(const Eigen::MatrixXd& H, const StageVariables& stages,
                                         double threshold) {
  const int T = static_cast<int>(stages.size()) - 1;
  std::vector<int> end(static_cast<size_t>(T) + 1, 0);
  for (int s = 1; s <= T; ++s) {
    // L L' = H[S, S] - threshold I for the current S = [s, e], grown one stage at a time.
    Eigen::MatrixXd L(0, 0);
    std::vector<int> idx;
    int e = s - 1;
    for (int next = s; next <= T; ++next) {
      const std::vector<int>& add = stages[static_cast<size_t>(next)];
      const auto m = static_cast<Eigen::Index>(idx.size()),
                 k = static_cast<Eigen::Index>(add.size());
      Eigen::MatrixXd C(m, k), D(k, k);
      for (Eigen::Index i = 0; i < m; ++i)
        for (Eigen::Index j = 0; j < k; ++j)
          C(i, j) = H(idx[static_cast<size_t>(i)], add[static_cast<size_t>(j)]);
      for (Eigen::Index i = 0; i < k; ++i)
        for (Eigen::Index j = 0; j < k; ++j)
          D(i, j) = H(add[static_cast<size_t>(i)], add[static_cast<size_t>(j)]);
      D.diagonal().array() -= threshold;
      const Eigen::MatrixXd X =
          m ? Eigen::MatrixXd(L.triangularView<Eigen::Lower>().solve(C)) : Eigen::MatrixXd(0, k);
      const Eigen::MatrixXd schur = D - X.transpose() * X;
      Eigen::LLT<Eigen::MatrixXd> llt(schur);
      if (k > 0 && llt.info() != Eigen::Success) break;
      Eigen::MatrixXd grown = Eigen::MatrixXd::Zero(m + k, m + k);
      grown.topLeftCorner(m, m) = L;
      grown.bottomLeftCorner(k, m) = X.transpose();
      if (k > 0) grown.bottomRightCorner(k, k) = llt.matrixL();
      L.swap(grown);
      idx.insert(idx.end(), add.begin(), add.end());
      e = next;
    }
    end[static_cast<size_t>(s)] = e;
  }
  return end;
}

std::vector<bool> subset_coordination(const Eigen::MatrixXd& H, const StageVariables& stages,
                                      double threshold) {
  const int T = static_cast<int>(stages.size()) - 1;
  if (T > 16)
    throw std::invalid_argument("subset_coordination: the all-subsets family needs T <= 16");
  const std::uint32_t count = 1u << T;
  std::vector<bool> pd(count, false);
  pd[0] = true;
  for (std::uint32_t mask = 1; mask < count; ++mask) {
    bool candidate = true;
    for (int t = 0; t < T && candidate; ++t)
      if ((mask >> t) & 1u) candidate = pd[mask & ~(1u << t)];
    if (!candidate) continue;
    std::vector<int> list;
    for (int t = 0; t < T; ++t)
      if ((mask >> t) & 1u) list.push_back(t + 1);
    Eigen::MatrixXd M = sub(H, variables_of(stages, list));
    M.diagonal().array() -= threshold;
    pd[mask] = M.rows() == 0 || Eigen::LLT<Eigen::MatrixXd>(M).info() == Eigen::Success;
  }
  return pd;
}

double min_eigenvalue_on_stages(const Eigen::MatrixXd& H, const StageVariables& stages,
                                const std::vector<int>& stage_list) {
  return min_eig(sub(H, variables_of(stages, stage_list)));
}

}  // namespace coordkit::classify
