#pragma once

// A small dense strictly convex QP solver, primal active-set (Nocedal & Wright, Algorithm 16.3):
//   minimise ½ xᵀ H x + gᵀ x   subject to   C x ≥ d,
// with H symmetric positive definite, started from a feasible x. N variables (compile time), at
// most MaxM inequality rows: fixed storage, solving never allocates.
//
// With H = L Lᵀ and w = Lᵀ x the problem becomes the least-distance problem
//   minimise ½ ‖w + ĝ‖²  subject to  Ĉ w ≥ d,   ĝ = L⁻¹ g,  Ĉ = C L⁻ᵀ,
// whose equality-constrained subproblems are projections: with Q an orthonormal basis of the
// working rows (Ĉ_Wᵀ = Q R, kept up to date by Gram–Schmidt as rows enter and leave),
//   p = −(I − Q Qᵀ)(w + ĝ),   multipliers R λ = Qᵀ (w + ĝ).
// A row enters when it blocks the step; the one with the most negative multiplier leaves when the
// step vanishes. Rows (nearly) dependent on the working set cannot block.

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <algorithm>
#include <cmath>

#include "uamp/model/demand.h"

namespace uamp::control::detail {

enum class QpStatus { kOptimal, kMaxIterations, kNotConvex };

template <int N, int MaxM>
class ActiveSetQp {
 public:
  using MatrixN = Eigen::Matrix<double, N, N>;
  using VectorN = Eigen::Matrix<double, N, 1>;
  using MatrixC = Eigen::Matrix<double, MaxM, N, Eigen::RowMajor>;
  using VectorM = Eigen::Matrix<double, MaxM, 1>;

  // Problem data, filled by the caller after Resize(); rows beyond m are ignored.
  MatrixN H;
  VectorN g;
  MatrixC C;
  VectorM d;

  /// Sets the number of rows m ≤ MaxM and zeroes the data.
  void Resize(int m) {
    UAMP_DEMAND(m >= 0 && m <= MaxM, "QP size out of range");
    H.setZero();
    g.setZero();
    C.topRows(m).setZero();
    d.head(m).setZero();
    m_ = m;
  }
  int rows() const { return m_; }

  /// Solves from the feasible point *x (overwritten by the solution). `initial_working` optionally
  /// lists rows active at *x to start the working set with.
  QpStatus Solve(VectorN* x, int max_iterations, const int* initial_working = nullptr,
                 int num_initial = 0) {
    llt_.compute(H);
    if (llt_.info() != Eigen::Success) return QpStatus::kNotConvex;
    // L⁻¹ once (one triangular solve against the identity), then ĝ and the rows of Ĉ by fixed-size
    // products: a triangular solve per row costs more than the product for these sizes.
    L_inv_.setIdentity();
    llt_.matrixL().solveInPlace(L_inv_);
    g_hat_.noalias() = L_inv_ * g;
    for (int j = 0; j < m_; ++j) {
      const VectorN row = L_inv_ * C.row(j).transpose();
      C_hat_.row(j) = row.transpose();
      row_norm_[j] = row.norm();
      in_working_[j] = false;
    }
    VectorN w = llt_.matrixU() * (*x);
    num_working_ = 0;
    for (int k = 0; k < num_initial; ++k) AddToWorkingSet(initial_working[k]);
    multipliers_.head(m_).setZero();
    QpStatus status = QpStatus::kMaxIterations;
    for (iterations_ = 0; iterations_ < max_iterations; ++iterations_) {
      const VectorN v = w + g_hat_;
      VectorN projected = v;
      for (int k = 0; k < num_working_; ++k) projected -= Q_.col(k).dot(v) * Q_.col(k);
      const VectorN p = -projected;
      if (p.norm() <= 1e-12 * (1.0 + v.norm())) {
        // Stationary on the working set: multipliers from R λ = Qᵀ v (back substitution).
        double lambda[N];
        for (int k = num_working_ - 1; k >= 0; --k) {
          double s = Q_.col(k).dot(v);
          for (int l = k + 1; l < num_working_; ++l) s -= R_(k, l) * lambda[l];
          lambda[k] = s / R_(k, k);
        }
        int leave = -1;
        double most_negative = -1e-12 * (1.0 + v.norm());
        for (int k = 0; k < num_working_; ++k) {
          if (lambda[k] < most_negative) {
            most_negative = lambda[k];
            leave = k;
          }
        }
        if (leave < 0) {
          for (int k = 0; k < num_working_; ++k) multipliers_[working_[k]] = lambda[k];
          status = QpStatus::kOptimal;
          break;
        }
        RemoveFromWorkingSet(leave);
        continue;
      }
      // Longest step along p that keeps every row outside the working set feasible.
      double step = 1.0;
      int blocking = -1;
      const double p_norm = p.norm();
      for (int j = 0; j < m_; ++j) {
        if (in_working_[j]) continue;
        const double cp = C_hat_.row(j).dot(p);
        if (cp >= -1e-12 * row_norm_[j] * p_norm) continue;
        const double slack = std::min(0.0, d[j] - C_hat_.row(j).dot(w));
        const double s = slack / cp;
        if (s < step) {
          step = s;
          blocking = j;
        }
      }
      w += step * p;
      if (blocking >= 0) AddToWorkingSet(blocking);
    }
    *x = w;
    llt_.matrixU().solveInPlace(*x);
    return status;
  }

  int iterations() const { return iterations_; }
  /// Multipliers of every row at the solution (0 for inactive rows).
  const VectorM& multipliers() const { return multipliers_; }

 private:
  // Appends row j to the orthonormal basis (Gram–Schmidt, twice for stability).
  void AddToWorkingSet(int j) {
    if (num_working_ >= N || in_working_[j]) return;
    VectorN a = C_hat_.row(j).transpose();
    VectorN q = a;
    double r[N] = {};
    for (int pass = 0; pass < 2; ++pass) {
      for (int k = 0; k < num_working_; ++k) {
        const double c = Q_.col(k).dot(q);
        r[k] += c;
        q -= c * Q_.col(k);
      }
    }
    const double norm = q.norm();
    if (!(norm > 1e-10 * row_norm_[j])) return;  // Dependent on the working set.
    Q_.col(num_working_) = q / norm;
    for (int k = 0; k < num_working_; ++k) R_(k, num_working_) = r[k];
    R_(num_working_, num_working_) = norm;
    working_[num_working_++] = j;
    in_working_[j] = true;
  }

  // Removes the k-th working row and rebuilds the basis of the others.
  void RemoveFromWorkingSet(int k) {
    int rows[N];
    int count = 0;
    for (int l = 0; l < num_working_; ++l) {
      if (l != k) rows[count++] = working_[l];
    }
    in_working_[working_[k]] = false;
    for (int l = 0; l < num_working_; ++l) in_working_[working_[l]] = false;
    num_working_ = 0;
    for (int l = 0; l < count; ++l) AddToWorkingSet(rows[l]);
  }

  int m_ = 0;
  int num_working_ = 0;
  int iterations_ = 0;
  int working_[N] = {};
  bool in_working_[MaxM] = {};
  double row_norm_[MaxM] = {};
  Eigen::LLT<MatrixN> llt_;
  MatrixN L_inv_ = MatrixN::Identity();
  VectorN g_hat_ = VectorN::Zero();
  MatrixC C_hat_ = MatrixC::Zero();
  MatrixN Q_ = MatrixN::Zero();
  MatrixN R_ = MatrixN::Zero();
  VectorM multipliers_ = VectorM::Zero();
};

}  // namespace uamp::control::detail
