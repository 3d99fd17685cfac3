// NLopt driver of the trajectory problem (C API: no exceptions cross it).

#include <nlopt.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>

#include "uamp/model/demand.h"
#include "uamp/planner/optimization.h"

namespace uamp::planner {

namespace {

struct CallbackData {
  TrajectoryProblem* problem = nullptr;
  const std::atomic<bool>* cancel = nullptr;
  nlopt_opt opt = nullptr;  // the optimiser to force-stop (the outer one)
  bool cancelled = false;
  // CCSAQ has no equality constraints: the chain rows h become h − ε ≤ 0 and −h − ε ≤ 0.
  bool equalities_as_inequalities = false;
  double equality_band = 0.0;
  // The objective NLopt sees is objective_scale × the problem's (see SolveTrajectoryProblem).
  double objective_scale = 1.0;
  Eigen::VectorXd c_eq;
  RowMajorMatrixXd jacobian_eq;
  // AUGLAG (with L-BFGS) hands both constraint callbacks one gradient buffer of its own, which
  // nothing but these callbacks writes, for the whole solve. The constraint rows are sparse (a
  // waypoint's n columns, or a segment's 2n), so instead of clearing the whole m × N buffer at
  // every evaluation only the blocks the previous call wrote are cleared. Any other buffer, or the
  // other algorithms (whose buffers are their own working storage), get the whole buffer cleared.
  bool reuse_gradient_buffer = false;
  const double* gradient_buffer = nullptr;  // the buffer `written` describes
  std::size_t zero_extent = 0;              // entries of it known to be zero outside `written`
  std::vector<TrajectoryProblem::JacobianBlock> written;
};

// Makes the m × n row-major gradient buffer `grad` all zero and returns the list the constraint
// function is to append its non-zero blocks to (null: the function clears the matrix itself).
std::vector<TrajectoryProblem::JacobianBlock>* PrepareJacobian(CallbackData* d, double* grad,
                                                               unsigned m, unsigned n) {
  if (!d->reuse_gradient_buffer) return nullptr;
  const std::size_t size = static_cast<std::size_t>(m) * n;
  if (grad != d->gradient_buffer) {
    d->gradient_buffer = grad;
    d->zero_extent = 0;
    d->written.clear();
  }
  for (const TrajectoryProblem::JacobianBlock& b : d->written) {
    std::fill_n(grad + static_cast<std::size_t>(b.row) * n + b.column, b.length, 0.0);
  }
  d->written.clear();
  if (size > d->zero_extent) {
    std::fill(grad + d->zero_extent, grad + size, 0.0);
    d->zero_extent = size;
  }
  return &d->written;
}

void PollCancel(CallbackData* d) {
  if (d->cancel && d->cancel->load(std::memory_order_relaxed) && !d->cancelled) {
    d->cancelled = true;
    nlopt_force_stop(d->opt);
  }
}

double ObjectiveCallback(unsigned n, const double* x, double* grad, void* data) {
  auto* d = static_cast<CallbackData*>(data);
  PollCancel(d);
  const Eigen::Map<const Eigen::VectorXd> z(x, n);
  Eigen::Map<Eigen::VectorXd> g(grad, grad ? n : 0);
  const double f = d->problem->Objective(z, g);
  if (grad) g *= d->objective_scale;
  return d->objective_scale * f;
}

void EqualityCallback(unsigned m, double* result, unsigned n, const double* x, double* grad,
                      void* data) {
  auto* d = static_cast<CallbackData*>(data);
  PollCancel(d);
  const Eigen::Map<const Eigen::VectorXd> z(x, n);
  Eigen::Map<Eigen::VectorXd> c(result, m);
  Eigen::Map<RowMajorMatrixXd> J(grad, grad ? m : 0, grad ? n : 0);
  d->problem->EqualityConstraints(z, c, J, grad ? PrepareJacobian(d, grad, m, n) : nullptr);
}

void InequalityCallback(unsigned m, double* result, unsigned n, const double* x, double* grad,
                        void* data) {
  auto* d = static_cast<CallbackData*>(data);
  PollCancel(d);
  TrajectoryProblem& p = *d->problem;
  const Eigen::Map<const Eigen::VectorXd> z(x, n);
  const int m_in = p.num_inequality_constraints();
  int offset = 0;
  if (d->equalities_as_inequalities) {
    const int m_eq = p.num_equality_constraints();
    d->c_eq.resize(m_eq);
    RowMajorMatrixXd none(0, 0);
    if (grad) {
      d->jacobian_eq.resize(m_eq, n);
      p.EqualityConstraints(z, d->c_eq, d->jacobian_eq);
    } else {
      p.EqualityConstraints(z, d->c_eq, none);
    }
    Eigen::Map<Eigen::VectorXd> c(result, m);
    c.head(m_eq) = d->c_eq.array() - d->equality_band;
    c.segment(m_eq, m_eq) = -d->c_eq.array() - d->equality_band;
    if (grad) {
      Eigen::Map<RowMajorMatrixXd> J(grad, m, n);
      J.topRows(m_eq) = d->jacobian_eq;
      J.middleRows(m_eq, m_eq) = -d->jacobian_eq;
    }
    offset = 2 * m_eq;
  }
  UAMP_DEMAND(static_cast<int>(m) == offset + m_in, "inequality count changed during a solve");
  Eigen::Map<Eigen::VectorXd> c(result + offset, m_in);
  Eigen::Map<RowMajorMatrixXd> J(grad ? grad + static_cast<std::size_t>(offset) * n : nullptr,
                                 grad ? m_in : 0, grad ? n : 0);
  // (offset > 0 only for CCSAQ, which never reuses its buffer.)
  p.InequalityConstraints(z, c, J, grad && offset == 0 ? PrepareJacobian(d, grad, m, n) : nullptr);
}

// Owns an nlopt_opt.
struct Opt {
  explicit Opt(nlopt_algorithm algorithm, unsigned n) : opt(nlopt_create(algorithm, n)) {}
  ~Opt() { nlopt_destroy(opt); }
  Opt(const Opt&) = delete;
  Opt& operator=(const Opt&) = delete;
  nlopt_opt opt;
};

// CCSA solves a dual problem (one variable per constraint row) at every inner iteration, by
// default to ftol_rel 1e-14 with up to 100000 evaluations: with hundreds of rows a single outer
// iteration can then take seconds. The approximation only has to be good enough to decide the
// next conservative step.
void LimitCcsaDual(nlopt_opt opt) {
  nlopt_set_param(opt, "dual_ftol_rel", 1e-8);
  nlopt_set_param(opt, "dual_maxeval", 200);
}

const char* ResultName(nlopt_result result) {
  const char* name = nlopt_result_to_string(result);
  return name ? name : "UNKNOWN";
}

}  // namespace

SolveReport SolveTrajectoryProblem(TrajectoryProblem* problem,
                                   const Eigen::Ref<const Eigen::VectorXd>& z0,
                                   const OptimizationOptions& options,
                                   const std::atomic<bool>* cancel) {
  using Clock = std::chrono::steady_clock;
  const Clock::time_point start = Clock::now();
  SolveReport report;
  const unsigned n = static_cast<unsigned>(problem->num_variables());
  UAMP_DEMAND(z0.size() == problem->num_variables(), "z0 has the wrong size");
  UAMP_DEMAND(options.algorithm != OptimizerAlgorithm::kNone, "no algorithm to solve with");
  std::vector<double> x(z0.data(), z0.data() + n);
  // Start inside the bounds: NLopt's algorithms assume it.
  for (unsigned i = 0; i < n; ++i) {
    x[i] = std::clamp(x[i], problem->lower_bounds()[i], problem->upper_bounds()[i]);
  }
  const int evaluations_before = problem->evaluations();
  // The objective is normalised to 1 at the start. AUGLAG picks its first penalty weight as
  // min(10, 2|f|/Σc²), i.e. 10 from a feasible start, whatever the objective's scale; relative to a
  // normalised objective that penalty keeps the first subproblem from cutting deep through
  // obstacles (measured on the grove step: 3× fewer evaluations, a lower optimum).
  Eigen::VectorXd none(0);
  const double f_start =
      problem->Objective(Eigen::Map<const Eigen::VectorXd>(x.data(), n), none);
  const double objective_scale = f_start > 1e-12 ? 1.0 / f_start : 1.0;
  std::ostringstream message;
  // Rounds: the first solve; a solve from the best feasible iterate after NLopt failed (a line
  // search that gave up on a kink of the distance function); solves that add step limits.
  constexpr int kMaxRounds = 4;
  for (int round = 0; round < kMaxRounds; ++round) {
    const double elapsed = std::chrono::duration<double>(Clock::now() - start).count();
    const int used = problem->evaluations() - evaluations_before;
    if (round > 0 && used >= options.max_evaluations) break;
    if (round > 0 && elapsed >= options.time_limit_s) {
      // Another round was due: stopping here would make the answer depend on the clock.
      report.timed_out = true;
      message << "; the wall-clock limit ran out before round " << round + 1;
      break;
    }

    nlopt_algorithm algorithm = NLOPT_LD_SLSQP;
    bool equalities_as_inequalities = false;
    switch (options.algorithm) {
      case OptimizerAlgorithm::kSlsqp:
        algorithm = NLOPT_LD_SLSQP;
        break;
      case OptimizerAlgorithm::kCcsaq:
        algorithm = NLOPT_LD_CCSAQ;
        equalities_as_inequalities = true;
        break;
      case OptimizerAlgorithm::kAuglag:
        algorithm = options.auglag_local == AuglagLocalAlgorithm::kLbfgs ? NLOPT_AUGLAG
                                                                         : NLOPT_AUGLAG_EQ;
        break;
      case OptimizerAlgorithm::kNone:
        break;
    }
    Opt outer(algorithm, n);
    if (!outer.opt) {
      report.message = "NLopt could not create the optimiser";
      report.nlopt_result = NLOPT_OUT_OF_MEMORY;
      break;
    }
    CallbackData data;
    data.problem = problem;
    data.cancel = cancel;
    data.opt = outer.opt;
    data.equalities_as_inequalities = equalities_as_inequalities;
    data.reuse_gradient_buffer = algorithm == NLOPT_AUGLAG;
    data.objective_scale = objective_scale;
    // Half the allowed chain error: the band must have an interior for CCSA's conservative steps.
    data.equality_band = 0.5 * options.max_chain_error;

    nlopt_set_lower_bounds(outer.opt, problem->lower_bounds().data());
    nlopt_set_upper_bounds(outer.opt, problem->upper_bounds().data());
    nlopt_set_min_objective(outer.opt, ObjectiveCallback, &data);
    const int m_eq = problem->num_equality_constraints();
    const int m_in = problem->num_inequality_constraints();
    const Eigen::VectorXd tol_eq = problem->EqualityTolerances();
    const Eigen::VectorXd tol_in = problem->InequalityTolerances();
    nlopt_result status = NLOPT_SUCCESS;
    if (equalities_as_inequalities) {
      Eigen::VectorXd tol(2 * m_eq + m_in);
      tol << tol_eq, tol_eq, tol_in;
      if (tol.size() > 0) {
        status = nlopt_add_inequality_mconstraint(outer.opt, static_cast<unsigned>(tol.size()),
                                                  InequalityCallback, &data, tol.data());
      }
    } else {
      if (m_eq > 0) {
        status = nlopt_add_equality_mconstraint(outer.opt, m_eq, EqualityCallback, &data,
                                                tol_eq.data());
      }
      if (status >= 0 && m_in > 0) {
        status = nlopt_add_inequality_mconstraint(outer.opt, m_in, InequalityCallback, &data,
                                                  tol_in.data());
      }
    }
    const double remaining_time = options.time_limit_s - elapsed;
    nlopt_set_maxeval(outer.opt, std::max(1, options.max_evaluations - used));
    nlopt_set_maxtime(outer.opt, std::max(1e-3, remaining_time));
    nlopt_set_ftol_rel(outer.opt, options.objective_tolerance);
    nlopt_set_xtol_rel(outer.opt, 1e-8);
    if (options.algorithm == OptimizerAlgorithm::kCcsaq) LimitCcsaDual(outer.opt);
    if (options.algorithm == OptimizerAlgorithm::kAuglag) {
      nlopt_algorithm local_algorithm = NLOPT_LD_LBFGS;
      if (options.auglag_local == AuglagLocalAlgorithm::kSlsqp) local_algorithm = NLOPT_LD_SLSQP;
      if (options.auglag_local == AuglagLocalAlgorithm::kCcsaq) local_algorithm = NLOPT_LD_CCSAQ;
      Opt local(local_algorithm, n);
      // The subproblems a tenth tighter than the outer tolerance (measured: looser subproblems
      // save evaluations but leave AUGLAG short of feasible more often).
      nlopt_set_ftol_rel(local.opt, 0.1 * options.objective_tolerance);
      nlopt_set_xtol_rel(local.opt, 1e-8);
      if (options.auglag_local == AuglagLocalAlgorithm::kCcsaq) LimitCcsaDual(local.opt);
      if (status >= 0) status = nlopt_set_local_optimizer(outer.opt, local.opt);
    }
    if (status < 0) {
      report.nlopt_result = status;
      report.message = std::string("NLopt rejected the problem: ") + ResultName(status) +
                       (nlopt_get_errmsg(outer.opt) ? std::string(" (") +
                                                          nlopt_get_errmsg(outer.opt) + ")"
                                                    : std::string());
      break;
    }
    double f = 0.0;
    std::vector<double> x_start = x;
    const nlopt_result result = nlopt_optimize(outer.opt, x.data(), &f);
    ++report.rounds;
    report.nlopt_result = result;
    message << (round ? "; " : "") << "round " << round + 1 << ": " << ResultName(result);
    if (result < 0 && result != NLOPT_ROUNDOFF_LIMITED && result != NLOPT_FORCED_STOP) {
      const char* error = nlopt_get_errmsg(outer.opt);
      if (error) message << " (" << error << ")";
    }
    if (!std::all_of(x.begin(), x.end(), [](double v) { return std::isfinite(v); })) {
      x = x_start;  // never hand back a non-finite point
      message << " (non-finite point discarded)";
    }
    if (data.cancelled) {
      report.cancelled = true;
      message << " (cancelled)";
      break;
    }
    if (result == NLOPT_MAXTIME_REACHED) {
      report.timed_out = true;
      break;
    }
    if (result < 0 && result != NLOPT_FORCED_STOP) {
      // NLopt gave up. Go on from the best feasible iterate if it is better than where this round
      // started; otherwise there is nothing to go on from.
      const auto& best = problem->best_feasible();
      const Eigen::Map<const Eigen::VectorXd> from(x_start.data(), n);
      if (best && problem->best_feasible_objective() < problem->Objective(from, none) * (1 - 1e-9)) {
        x.assign(best->data(), best->data() + n);
        message << ", restarting from the best feasible iterate";
        continue;
      }
      break;
    }
    // Constraint generation: enable the step limits this answer violates and solve again.
    const Eigen::Map<const Eigen::VectorXd> z(x.data(), n);
    const int added = problem->EnableStepLimits(z, 1.0);
    if (added == 0) break;
    message << ", " << added << " step limits added";
  }
  report.z = Eigen::Map<const Eigen::VectorXd>(x.data(), n);
  report.evaluations = problem->evaluations() - evaluations_before;
  report.time_s = std::chrono::duration<double>(Clock::now() - start).count();
  report.message = report.message.empty() ? message.str() : report.message;
  return report;
}

}  // namespace uamp::planner
