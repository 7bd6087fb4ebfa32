#pragma once
// Entropic optimal transport for the paper's OT baselines: the Sinkhorn iteration stabilised in
// the log domain (Schmitzer 2019, "Stabilized sparse scaling algorithms"). The scalings u, v are
// kept as exp(alpha / eps) * u~ and exp(beta / eps) * v~: the iteration multiplies by the kernel
// K~ = exp((alpha_i + beta_j - C_ij) / eps), and whenever u~ or v~ grow past a threshold they are
// absorbed into the log potentials alpha, beta and K~ is rebuilt. A half-step whose kernel sums
// underflow is done as an exact log-sum-exp update instead. The iterates are POT's
// ot.sinkhorn(a, b, C, reg) (sinkhorn_knopp: v first, then u, from u = 1/n), so the plans agree
// with POT's for the same iteration count; the fast path costs two matrix-vector products per
// iteration, and costs far above epsilon neither underflow nor give NaN.

#include <cmath>
#include <limits>
#include <string>
#include <type_traits>

#include <Eigen/Core>

#include "hudor/reward/error.hpp"

namespace hudor::reward {

/// Ground costs between two sets of vectors (one per row).
enum class Cost {
  cosine,             ///< 1 - x.y / (|x| |y|), in [0, 2] (FISH, the reference's Image-OT)
  squared_euclidean,  ///< |x - y|^2 (POT's ot.dist default)
};

/// Options of sinkhorn. Defaults: the reference's ot.sinkhorn(reg = 0.01, numItermax = 100) and
/// POT's stopThr = 1e-9.
struct SinkhornOptions {
  double epsilon = 0.01;       ///< entropic regularisation, in cost units
  int max_iterations = 100;    ///< full (v, u) updates at most
  double tolerance = 1e-9;     ///< stop when || P^T 1 - b ||_2 falls below this (0: run every iteration)
  /// Absorb u~, v~ into the potentials when one exceeds this; 0 picks 1e100 for double and 1e6 for
  /// float (entries of K~ that underflowed at the last absorption then stay below 1e-108, resp.
  /// 1e-26, of the plan). POT's sinkhorn_stabilized uses 1e3, which rebuilds the kernel far more often.
  double absorb_threshold = 0;
};

/// What sinkhorn did.
struct SinkhornResult {
  int iterations = 0;          ///< full (v, u) updates done
  double marginal_error = 0;   ///< || P^T 1 - b ||_2 of the returned plan (P 1 = a exactly)
  bool converged = false;      ///< marginal_error < tolerance
};

/// Buffers of sinkhorn for an n x m problem; sinkhorn allocates nothing once sized.
template <class Scalar>
struct SinkhornWorkspace {
  using Vector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;
  Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic> kernel;
  Vector u, v, alpha, beta, kernel_t_u, kernel_v;

  SinkhornWorkspace() = default;
  SinkhornWorkspace(Eigen::Index n, Eigen::Index m) { resize(n, m); }
  void resize(Eigen::Index n, Eigen::Index m) {
    if (kernel.rows() != n || kernel.cols() != m) kernel.resize(n, m);
    for (Vector* x : {&u, &alpha, &kernel_v})
      if (x->size() != n) x->resize(n);
    for (Vector* x : {&v, &beta, &kernel_t_u})
      if (x->size() != m) x->resize(m);
  }
};

namespace internal {

template <class Scalar, class DerivedC>
void rebuild_kernel(SinkhornWorkspace<Scalar>& w, const Eigen::MatrixBase<DerivedC>& cost, Scalar eps) {
  // Column by column: contiguous arrays, so Eigen's vectorised exp applies.
  const Scalar inv_eps = Scalar(1) / eps;
  for (Eigen::Index j = 0; j < cost.cols(); ++j)
    w.kernel.col(j).array() =
        ((w.alpha.array() + w.beta(j) - cost.col(j).template cast<Scalar>().array()) * inv_eps).exp();
}

// Moves u~, v~ into the log potentials (u~ = v~ = 1); the caller rebuilds the kernel.
template <class Scalar>
void absorb_potentials(SinkhornWorkspace<Scalar>& w, Scalar eps) {
  w.alpha += eps * w.u.array().log().matrix();
  w.beta += eps * w.v.array().log().matrix();
  w.u.setOnes();
  w.v.setOnes();
}

// Exact log-domain half-step for the potentials `target` given the others (u~ = v~ = 1 first):
// target_k = eps log(mass_k) - eps log sum_l exp((other_l - C_kl) / eps), with C oriented so k is
// its row.
template <class Scalar, class DerivedC, class DerivedMass>
void log_update(Eigen::Matrix<Scalar, Eigen::Dynamic, 1>& target, const Eigen::Matrix<Scalar, Eigen::Dynamic, 1>& other,
                const Eigen::MatrixBase<DerivedC>& cost_rows, const Eigen::MatrixBase<DerivedMass>& mass, Scalar eps) {
  for (Eigen::Index k = 0; k < cost_rows.rows(); ++k) {
    Scalar top = -std::numeric_limits<Scalar>::infinity();
    for (Eigen::Index l = 0; l < cost_rows.cols(); ++l)
      top = std::max(top, (other(l) - static_cast<Scalar>(cost_rows(k, l))) / eps);
    Scalar sum = 0;
    for (Eigen::Index l = 0; l < cost_rows.cols(); ++l)
      sum += std::exp((other(l) - static_cast<Scalar>(cost_rows(k, l))) / eps - top);
    target(k) = eps * (std::log(static_cast<Scalar>(mass(k))) - top - std::log(sum));
  }
}

template <class Derived>
bool all_positive_finite(const Eigen::MatrixBase<Derived>& x) {
  using Scalar = typename Derived::Scalar;
  return ((x.array() > std::numeric_limits<Scalar>::min()) && (x.array() <= std::numeric_limits<Scalar>::max())).all();
}

}  // namespace internal

/// Entropic transport plan between the marginals a (n) and b (m) under the cost C (n x m) into
/// plan_out (n x m): P = argmin <P, C> - eps H(P) subject to P 1 = a, P^T 1 = b. a and b are
/// positive and each sums to 1, C finite (check_sinkhorn_inputs). Allocation-free and noexcept when
/// the workspace is already n x m.
template <class DerivedA, class DerivedB, class DerivedC, class DerivedP>
SinkhornResult sinkhorn(const Eigen::MatrixBase<DerivedA>& a, const Eigen::MatrixBase<DerivedB>& b,
                        const Eigen::MatrixBase<DerivedC>& cost, const SinkhornOptions& options,
                        SinkhornWorkspace<typename DerivedP::Scalar>& w, const Eigen::MatrixBase<DerivedP>& plan_out_) {
  using Scalar = typename DerivedP::Scalar;
  auto& plan_out = const_cast<Eigen::MatrixBase<DerivedP>&>(plan_out_);
  const Eigen::Index n = cost.rows(), m = cost.cols();
  eigen_assert(a.size() == n && b.size() == m && plan_out.rows() == n && plan_out.cols() == m);
  w.resize(n, m);
  const auto eps = static_cast<Scalar>(options.epsilon);
  const Scalar tau = options.absorb_threshold > 0 ? static_cast<Scalar>(options.absorb_threshold)
                     : std::is_same_v<Scalar, float>  ? Scalar(1e6)
                                                      : Scalar(1e100);
  const auto a_s = a.template cast<Scalar>();
  const auto b_s = b.template cast<Scalar>();

  // Start from POT's u = 1/n; beta = the column minima of C makes every column of K~ peak at 1.
  w.alpha.setZero();
  for (Eigen::Index j = 0; j < m; ++j) w.beta(j) = static_cast<Scalar>(cost.col(j).minCoeff());
  w.u.setConstant(Scalar(1) / Scalar(n));
  w.v.setOnes();
  internal::rebuild_kernel(w, cost, eps);

  SinkhornResult result;
  for (int it = 0; it < options.max_iterations; ++it) {
    w.kernel_t_u.noalias() = w.kernel.transpose() * w.u;
    if (it > 0) {
      // The column marginal of the current plan: free, since the v-update needs K~^T u~ anyway.
      result.marginal_error = static_cast<double>((w.v.cwiseProduct(w.kernel_t_u) - b_s).norm());
      if (result.marginal_error < options.tolerance) {
        result.converged = true;
        break;
      }
    }
    if (internal::all_positive_finite(w.kernel_t_u)) {
      w.v = b_s.cwiseQuotient(w.kernel_t_u);
    } else {
      internal::absorb_potentials(w, eps);
      internal::log_update(w.beta, w.alpha, cost.transpose(), b_s, eps);
      internal::rebuild_kernel(w, cost, eps);
    }
    w.kernel_v.noalias() = w.kernel * w.v;
    if (internal::all_positive_finite(w.kernel_v)) {
      w.u = a_s.cwiseQuotient(w.kernel_v);
    } else {
      internal::absorb_potentials(w, eps);
      internal::log_update(w.alpha, w.beta, cost, a_s, eps);
      internal::rebuild_kernel(w, cost, eps);
    }
    result.iterations = it + 1;
    // As POT's sinkhorn_stabilized: only large scalings threaten overflow (a tiny u~ makes v~ large).
    if (w.u.maxCoeff() > tau || w.v.maxCoeff() > tau) {
      internal::absorb_potentials(w, eps);
      internal::rebuild_kernel(w, cost, eps);
    }
  }
  if (!result.converged) {
    w.kernel_t_u.noalias() = w.kernel.transpose() * w.u;
    result.marginal_error = static_cast<double>((w.v.cwiseProduct(w.kernel_t_u) - b_s).norm());
    result.converged = result.marginal_error < options.tolerance;
  }
  plan_out = w.u.asDiagonal() * w.kernel * w.v.asDiagonal();
  return result;
}

/// Checks the inputs of sinkhorn; throws RewardError naming the field and the value.
template <class DerivedA, class DerivedB, class DerivedC>
void check_sinkhorn_inputs(const Eigen::MatrixBase<DerivedA>& a, const Eigen::MatrixBase<DerivedB>& b,
                           const Eigen::MatrixBase<DerivedC>& cost, const SinkhornOptions& options) {
  if (cost.rows() < 1 || cost.cols() < 1)
    throw RewardError("sinkhorn: field 'cost': empty " + std::to_string(cost.rows()) + " x " +
                      std::to_string(cost.cols()) + " matrix");
  if (a.size() != cost.rows() || b.size() != cost.cols())
    throw RewardError("sinkhorn: field 'marginals': sizes " + std::to_string(a.size()) + " and " +
                      std::to_string(b.size()) + " do not match the " + std::to_string(cost.rows()) + " x " +
                      std::to_string(cost.cols()) + " cost");
  if (!cost.allFinite()) throw RewardError("sinkhorn: field 'cost': holds a non-finite value");
  const auto check_marginal = [](const auto& x, const std::string& name) {
    if (!x.allFinite() || (x.array() <= 0).any())
      throw RewardError("sinkhorn: field '" + name + "': every entry must be positive and finite");
    if (std::abs(static_cast<double>(x.sum()) - 1.0) > 1e-6)
      throw RewardError("sinkhorn: field '" + name + "': sums to " + std::to_string(static_cast<double>(x.sum())) +
                        ", expected 1");
  };
  check_marginal(a, "a");
  check_marginal(b, "b");
  if (!(options.epsilon > 0) || !std::isfinite(options.epsilon))
    throw RewardError("sinkhorn: field 'epsilon': " + std::to_string(options.epsilon) + ", expected > 0");
  if (options.max_iterations < 1)
    throw RewardError("sinkhorn: field 'max_iterations': " + std::to_string(options.max_iterations) +
                      ", expected at least 1");
  if (!(options.tolerance >= 0))
    throw RewardError("sinkhorn: field 'tolerance': " + std::to_string(options.tolerance) + ", expected >= 0");
  if (!(options.absorb_threshold == 0 || options.absorb_threshold > 1))
    throw RewardError("sinkhorn: field 'absorb_threshold': " + std::to_string(options.absorb_threshold) +
                      ", expected 0 (automatic) or > 1");
}

/// The transport plan (checked inputs, fresh workspace); throws RewardError on bad inputs.
template <class DerivedA, class DerivedB, class DerivedC>
[[nodiscard]] Eigen::Matrix<typename DerivedC::Scalar, Eigen::Dynamic, Eigen::Dynamic> sinkhorn(
    const Eigen::MatrixBase<DerivedA>& a, const Eigen::MatrixBase<DerivedB>& b, const Eigen::MatrixBase<DerivedC>& cost,
    const SinkhornOptions& options = {}, SinkhornResult* result = nullptr) {
  check_sinkhorn_inputs(a, b, cost, options);
  using Scalar = typename DerivedC::Scalar;
  SinkhornWorkspace<Scalar> workspace(cost.rows(), cost.cols());
  Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic> plan(cost.rows(), cost.cols());
  const auto r = sinkhorn(a, b, cost, options, workspace, plan);
  if (result) *result = r;
  return plan;
}

/// The cost matrix between the rows of X (n x d) and of Y (m x d) into cost_out (n x m). For the
/// cosine cost every row must have a non-zero norm (check_cost_inputs).
template <class DerivedX, class DerivedY, class DerivedC>
void cost_matrix(const Eigen::MatrixBase<DerivedX>& x, const Eigen::MatrixBase<DerivedY>& y, Cost cost,
                 const Eigen::MatrixBase<DerivedC>& cost_out_) {
  auto& cost_out = const_cast<Eigen::MatrixBase<DerivedC>&>(cost_out_);
  using Scalar = typename DerivedC::Scalar;
  eigen_assert(x.cols() == y.cols() && cost_out.rows() == x.rows() && cost_out.cols() == y.rows());
  cost_out.noalias() = x.template cast<Scalar>() * y.template cast<Scalar>().transpose();
  // Each row norm once: scale the rows of the products by x's norms, the columns by y's.
  if (cost == Cost::cosine) {
    for (Eigen::Index i = 0; i < x.rows(); ++i) cost_out.row(i) /= static_cast<Scalar>(x.row(i).norm());
    for (Eigen::Index j = 0; j < y.rows(); ++j)
      cost_out.col(j) = (Scalar(1) - cost_out.col(j).array() / static_cast<Scalar>(y.row(j).norm())).matrix();
  } else {
    // |x|^2 + |y|^2 - 2 x.y can round below 0 for near-equal rows; the cost is a distance.
    cost_out *= Scalar(-2);
    for (Eigen::Index i = 0; i < x.rows(); ++i)
      cost_out.row(i).array() += static_cast<Scalar>(x.row(i).squaredNorm());
    for (Eigen::Index j = 0; j < y.rows(); ++j)
      cost_out.col(j) = (cost_out.col(j).array() + static_cast<Scalar>(y.row(j).squaredNorm())).cwiseMax(Scalar(0)).matrix();
  }
}

/// Checks the inputs of cost_matrix; throws RewardError naming the set, the row and the value.
template <class DerivedX, class DerivedY>
void check_cost_inputs(const Eigen::MatrixBase<DerivedX>& x, const Eigen::MatrixBase<DerivedY>& y, Cost cost,
                       const std::string& x_name = "x", const std::string& y_name = "y") {
  if (x.rows() < 1 || y.rows() < 1)
    throw RewardError("cost: field 'rows': " + x_name + " has " + std::to_string(x.rows()) + ", " + y_name + " has " +
                      std::to_string(y.rows()) + " vectors, expected at least 1 each");
  if (x.cols() != y.cols())
    throw RewardError("cost: field 'dimension': " + x_name + " has " + std::to_string(x.cols()) + ", " + y_name +
                      " has " + std::to_string(y.cols()));
  const auto check = [cost](const auto& z, const std::string& name) {
    if (!z.allFinite()) throw RewardError("cost: field '" + name + "': holds a non-finite value");
    if (cost != Cost::cosine) return;
    for (Eigen::Index i = 0; i < z.rows(); ++i)
      if (!(z.row(i).norm() > 0))
        throw RewardError("cost: field '" + name + "': row " + std::to_string(i) +
                          " has norm 0, the cosine cost is undefined");
  };
  check(x, x_name);
  check(y, y_name);
}

/// The cost matrix (checked inputs); throws RewardError on bad inputs.
template <class DerivedX, class DerivedY>
[[nodiscard]] Eigen::Matrix<typename DerivedX::Scalar, Eigen::Dynamic, Eigen::Dynamic> cost_matrix(
    const Eigen::MatrixBase<DerivedX>& x, const Eigen::MatrixBase<DerivedY>& y, Cost cost) {
  check_cost_inputs(x, y, cost);
  Eigen::Matrix<typename DerivedX::Scalar, Eigen::Dynamic, Eigen::Dynamic> c(x.rows(), y.rows());
  cost_matrix(x, y, cost, c);
  return c;
}

}  // namespace hudor::reward
