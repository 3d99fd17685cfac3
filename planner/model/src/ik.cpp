#include "uamp/model/ik.h"

#include <Eigen/Cholesky>
#include <algorithm>

#include "uamp/model/demand.h"

namespace uamp::planner {

IkWorkspace::IkWorkspace(const Model& model)
    : kinematics(MakeKinematicsData(model)), J_block(6, model.num_positions()) {}

namespace {

// Stacks every target's residual and Jacobian; returns the max-abs residual.
double Evaluate(const Model& model, const std::vector<PoseTarget>& targets,
                const Eigen::VectorXd& x, IkWorkspace* w) {
  CalcForwardKinematics(model, Eigen::Isometry3d::Identity(), x, &w->kinematics);
  for (std::size_t t = 0; t < targets.size(); ++t) {
    const PoseTarget& target = targets[t];
    w->r.segment<6>(6 * t) = CalcPoseResidual(model, w->kinematics, target.link,
                                              target.X_W_target, target.weights, w->J_block);
    w->J.middleRows<6>(6 * t) = w->J_block;
  }
  return w->r.size() ? w->r.cwiseAbs().maxCoeff() : 0.0;
}

}  // namespace

IkResult SolveIk(const Model& model, const std::vector<PoseTarget>& targets,
                 const std::vector<bool>& fixed, const IkOptions& options, Eigen::VectorXd* x,
                 IkWorkspace* w) {
  const int n = model.num_positions();
  UAMP_DEMAND(x->size() == n, "IK start has the wrong size");
  UAMP_DEMAND(fixed.empty() || static_cast<int>(fixed.size()) == n, "fixed mask size");
  const int m = 6 * static_cast<int>(targets.size());
  w->J.resize(m, n);
  w->r.resize(m);
  const Eigen::VectorXd lower = model.PositionLowerLimits();
  const Eigen::VectorXd upper = model.PositionUpperLimits();
  *x = x->cwiseMax(lower).cwiseMin(upper);

  IkResult result;
  double error = Evaluate(model, targets, *x, w);
  double current_sq = w->r.squaredNorm();
  double lambda = options.damping;
  Eigen::MatrixXd H(n, n);
  Eigen::VectorXd g(n);
  Eigen::VectorXd candidate(n);
  for (result.iterations = 0; result.iterations < options.max_iterations; ++result.iterations) {
    if (error < options.tolerance) break;
    if (!fixed.empty()) {
      for (int i = 0; i < n; ++i) {
        if (fixed[i]) w->J.col(i).setZero();
      }
    }
    H.noalias() = w->J.transpose() * w->J;
    g.noalias() = w->J.transpose() * w->r;
    H.diagonal().array() += lambda * (1.0 + current_sq);
    for (int i = 0; i < n; ++i) {
      if (H(i, i) == 0.0) H(i, i) = 1.0;  // a variable that no target depends on
    }
    Eigen::VectorXd step = -H.ldlt().solve(g);
    const double largest = step.cwiseAbs().maxCoeff();
    if (largest > options.max_step) step *= options.max_step / largest;
    candidate = (*x + step).cwiseMax(lower).cwiseMin(upper);
    const double candidate_error = Evaluate(model, targets, candidate, w);
    const double candidate_sq = w->r.squaredNorm();
    if (candidate_sq < current_sq) {
      // Accept: the workspace already holds the candidate's residual and Jacobian.
      *x = candidate;
      current_sq = candidate_sq;
      error = candidate_error;
      lambda = std::max(lambda * 0.3, 1e-12);
    } else {
      lambda *= 10.0;
      if (lambda > 1e6) break;
      error = Evaluate(model, targets, *x, w);
    }
  }
  result.residual = error;
  result.converged = error < options.tolerance;
  return result;
}

}  // namespace uamp::planner
