#include "coordkit/classify/second_order.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "coordkit/classify/definiteness.hpp"
#include "coordkit/classify/symmetric_matrices.hpp"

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
  return symmetric_eigenvalues(M).minCoeff();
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
    const Eigen::VectorXd ev = symmetric_eigenvalues(Hs);
    scale = std::max(1.0, ev.cwiseAbs().maxCoeff());
    v.full.min_eigenvalue = ev.minCoeff();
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

namespace {

// A Cholesky factor L L' = M of a growing and shrinking window of stages, M = H - threshold I on
// the window's variables. Appending a stage is one block step; dropping the first stage is a
// rank-k update of the trailing factor (A22 = L21 L21' + L22 L22'), so a sweep over all starts
// costs O(T) block operations.
class WindowFactor {
 public:
  WindowFactor(const Eigen::MatrixXd& H, double threshold) : H_(H), threshold_(threshold) {}

  // Appends the variables `add`; false (and no change) when the result is not positive definite.
  bool append(const std::vector<int>& add) {
    const auto m = static_cast<Eigen::Index>(idx_.size()),
               k = static_cast<Eigen::Index>(add.size());
    if (k == 0) return true;
    Eigen::MatrixXd C(m, k), D(k, k);
    for (Eigen::Index i = 0; i < m; ++i)
      for (Eigen::Index j = 0; j < k; ++j)
        C(i, j) = H_(idx_[static_cast<size_t>(i)], add[static_cast<size_t>(j)]);
    for (Eigen::Index i = 0; i < k; ++i)
      for (Eigen::Index j = 0; j < k; ++j)
        D(i, j) = H_(add[static_cast<size_t>(i)], add[static_cast<size_t>(j)]);
    D.diagonal().array() -= threshold_;
    const Eigen::MatrixXd X =
        m ? Eigen::MatrixXd(L_.triangularView<Eigen::Lower>().solve(C)) : Eigen::MatrixXd(0, k);
    const Cholesky llt(D - X.transpose() * X);
    if (!llt.ok()) return false;
    Eigen::MatrixXd grown = Eigen::MatrixXd::Zero(m + k, m + k);
    grown.topLeftCorner(m, m) = L_;
    grown.bottomLeftCorner(k, m) = X.transpose();
    grown.bottomRightCorner(k, k) = llt.lower();
    L_.swap(grown);
    idx_.insert(idx_.end(), add.begin(), add.end());
    return true;
  }

  // Drops the first `k` variables of the window.
  void drop_front(size_t k) {
    const auto kk = static_cast<Eigen::Index>(k), m = static_cast<Eigen::Index>(idx_.size()) - kk;
    Eigen::MatrixXd L22 = L_.bottomRightCorner(m, m);
    const Eigen::MatrixXd L21 = L_.bottomLeftCorner(m, kk);
    for (Eigen::Index c = 0; c < kk; ++c) rank_one_update(L22, L21.col(c));
    L_.swap(L22);
    idx_.erase(idx_.begin(), idx_.begin() + static_cast<long>(k));
  }

 private:
  // L L' + x x' = L+ L+' in place (Givens-style update of a lower Cholesky factor).
  static void rank_one_update(Eigen::MatrixXd& L, Eigen::VectorXd x) {
    for (Eigen::Index k = 0; k < L.rows(); ++k) {
      const double r = std::hypot(L(k, k), x(k)), c = r / L(k, k), s = x(k) / L(k, k);
      L(k, k) = r;
      for (Eigen::Index i = k + 1; i < L.rows(); ++i) {
        L(i, k) = (L(i, k) + s * x(i)) / c;
        x(i) = c * x(i) - s * L(i, k);
      }
    }
  }

  const Eigen::MatrixXd& H_;
  double threshold_;
  Eigen::MatrixXd L_ = Eigen::MatrixXd(0, 0);
  std::vector<int> idx_;
};

}  // namespace

std::vector<int> contiguous_coordination(const Eigen::MatrixXd& H, const StageVariables& stages,
                                         double threshold) {
  // Two pointers: [s, e] positive definite implies [s + 1, e] is, so the end never moves back.
  const int T = static_cast<int>(stages.size()) - 1;
  std::vector<int> end(static_cast<size_t>(T) + 1, 0);
  WindowFactor window(H, threshold);
  int e = 0;  // the window is [s, e]; empty when e < s
  for (int s = 1; s <= T; ++s) {
    if (e < s - 1) e = s - 1;
    while (e < T && window.append(stages[static_cast<size_t>(e) + 1])) ++e;
    end[static_cast<size_t>(s)] = e;
    if (e >= s) window.drop_front(stages[static_cast<size_t>(s)].size());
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
    pd[mask] = cholesky_succeeds(M);
  }
  return pd;
}

double min_eigenvalue_on_stages(const Eigen::MatrixXd& H, const StageVariables& stages,
                                const std::vector<int>& stage_list) {
  return min_eig(sub(H, variables_of(stages, stage_list)));
}

}  // namespace coordkit::classify
