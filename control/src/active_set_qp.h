#pragma once

// A small dense strictly convex QP solver, primal active-set (Nocedal & Wright, Algorithm 16.3):
//   minimise ½ xᵀ H x + gᵀ x   subject to   C x ≥ d,
// with H symmetric positive definite, started from a feasible x. Storage is fixed at compile time
// (MaxN variables, MaxM inequality rows): solving never allocates.
//
// Each iteration solves the equality-constrained subproblem on the working set with the Cholesky
// factor L of H (computed once per solve): with Y = L⁻¹ A_Wᵀ and v = L⁻¹ (H x + g),
//   (Yᵀ Y) λ = Yᵀ v,   p = −L⁻ᵀ (v − Y λ).
// A constraint enters the working set when it blocks the step; the one with the most negative
// multiplier leaves when the step is zero. Rows nearly parallel to the step cannot block, so
// dependent rows never enter.

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <algorithm>
#include <cmath>

#include "uamp/planner/demand.h"

namespace uamp::control::detail {

enum class QpStatus { kOptimal, kMaxIterations, kNotConvex };

template <int MaxN, int MaxM>
class ActiveSetQp {
 public:
  using MatrixN = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, MaxN, MaxN>;
  using VectorN = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, MaxN, 1>;
  using MatrixC = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor, MaxM, MaxN>;
  using VectorM = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, MaxM, 1>;

  // Problem data, filled by the caller after Resize().
  MatrixN H;
  VectorN g;
  MatrixC C;
  VectorM d;

  /// Sets the problem size (n variables, m rows) and zeroes the data. n ≤ MaxN, m ≤ MaxM.
  void Resize(int n, int m) {
    UAMP_DEMAND(n > 0 && n <= MaxN && m >= 0 && m <= MaxM, "QP size out of range");
    H.setZero(n, n);
    g.setZero(n);
    C.setZero(m, n);
    d.setZero(m);
    n_ = n;
    m_ = m;
  }

  /// Solves from the feasible point *x (size n; it is overwritten by the solution). Constraints
  /// violated at the start by more than `feasibility_tolerance` are a caller bug.
  QpStatus Solve(VectorN* x, int max_iterations) {
    UAMP_DEMAND(x->size() == n_, "QP start has the wrong size");
    llt_.compute(H);
    if (llt_.info() != Eigen::Success) return QpStatus::kNotConvex;
    num_working_ = 0;
    iterations_ = 0;
    multipliers_.setZero(m_);
    VectorN p(n_);
    VectorN gk(n_);
    VectorN v(n_);
    VectorN lambda;
    for (; iterations_ < max_iterations; ++iterations_) {
      gk.noalias() = H * (*x);
      gk += g;
      v = gk;
      llt_.matrixL().solveInPlace(v);
      if (num_working_ > 0) {
        Y_.resize(n_, num_working_);
        for (int k = 0; k < num_working_; ++k) Y_.col(k) = C.row(working_[k]).transpose();
        llt_.matrixL().solveInPlace(Y_);
        S_.resize(num_working_, num_working_);
        S_.noalias() = Y_.transpose() * Y_;
        rhs_.resize(num_working_);
        rhs_.noalias() = Y_.transpose() * v;
        ldlt_.compute(S_);
        lambda = ldlt_.solve(rhs_);
        v.noalias() -= Y_ * lambda;
      } else {
        lambda.resize(0);
      }
      p = -v;
      llt_.matrixU().solveInPlace(p);

      // Stationary on the working set when the step's objective gain ½ pᵀHp is at round-off
      // level (a test on |p| alone is fooled by ill-conditioned H).
      Hp_.noalias() = H * p;
      const double gain = 0.5 * p.dot(Hp_);
      const double level = std::abs(g.dot(*x)) + x->dot(H * (*x)) + 1.0;
      if (gain <= 1e-14 * level ||
          p.template lpNorm<Eigen::Infinity>() <= 1e-15 * (1.0 + x->template lpNorm<Eigen::Infinity>())) {
        // Stationary on the working set: optimal if every multiplier is non-negative.
        int leave = -1;
        double most_negative = -1e-12;
        for (int k = 0; k < num_working_; ++k) {
          if (lambda[k] < most_negative) {
            most_negative = lambda[k];
            leave = k;
          }
        }
        if (leave < 0) {
          for (int k = 0; k < num_working_; ++k) multipliers_[working_[k]] = lambda[k];
          return QpStatus::kOptimal;
        }
        working_[leave] = working_[--num_working_];
        continue;
      }
      // Longest step along p that keeps every row outside the working set feasible.
      double step = 1.0;
      int blocking = -1;
      const double p_norm = p.norm();
      for (int j = 0; j < m_; ++j) {
        if (InWorkingSet(j)) continue;
        const double cp = C.row(j).dot(p);
        if (cp >= -1e-12 * C.row(j).norm() * p_norm) continue;
        const double slack = std::min(0.0, d[j] - C.row(j).dot(*x));
        const double s = slack / cp;
        if (s < step) {
          step = s;
          blocking = j;
        }
      }
      *x += step * p;
      if (blocking >= 0 && num_working_ < n_) working_[num_working_++] = blocking;
    }
    return QpStatus::kMaxIterations;
  }

  int iterations() const { return iterations_; }
  /// Multipliers of every row at the solution (0 for inactive rows).
  const VectorM& multipliers() const { return multipliers_; }

 private:
  bool InWorkingSet(int j) const {
    for (int k = 0; k < num_working_; ++k) {
      if (working_[k] == j) return true;
    }
    return false;
  }

  int n_ = 0;
  int m_ = 0;
  int num_working_ = 0;
  int iterations_ = 0;
  int working_[MaxN] = {};
  Eigen::LLT<MatrixN> llt_;
  Eigen::LDLT<MatrixN> ldlt_;
  MatrixN Y_;
  MatrixN S_;
  VectorN rhs_;
  VectorN Hp_;
  VectorM multipliers_;
};

}  // namespace uamp::control::detail
