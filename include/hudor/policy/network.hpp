#pragma once
// A small network toolkit for state-based reinforcement learning: Linear, ReLU, Tanh and
// LayerNorm layers with explicit backward passes, orthogonal initialisation and Adam.
//
// Layout: a batch is a features x batch column-major matrix, so each sample (a column) is
// contiguous ("batch-major" storage). Every buffer is allocated at construction for a maximum
// batch; forward() and backward() work on the first `batch` columns and allocate nothing (Eigen's
// GEMM keeps its packing panels on the stack up to EIGEN_STACK_ALLOCATION_LIMIT, 128 KiB by
// default, which covers hidden sizes up to a few hundred; see docs/perf/policy.md).
// All parameters of a network live in one flat vector, so Adam, soft target updates and
// checkpoints are single passes over contiguous memory.

#include <cassert>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "hudor/policy/checkpoint.hpp"
#include "hudor/policy/error.hpp"
#include "hudor/policy/rng.hpp"

namespace hudor::policy::nn {

using Eigen::Index;
template <class Scalar>
using Matrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
template <class Scalar>
using Vector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;
template <class Scalar>
using MatrixRef = Eigen::Ref<Matrix<Scalar>>;
template <class Scalar>
using ConstMatrixRef = Eigen::Ref<const Matrix<Scalar>>;

/// y = W x + b. W (out x in, column-major) then b (out) sit at `offset` in a flat parameter vector.
template <class Scalar>
struct Linear {
  Index in = 0;
  Index out = 0;
  Index offset = 0;

  [[nodiscard]] Index num_params() const { return out * in + out; }
  [[nodiscard]] auto weight(const Scalar* p) const { return Eigen::Map<const Matrix<Scalar>>(p + offset, out, in); }
  [[nodiscard]] auto bias(const Scalar* p) const { return Eigen::Map<const Vector<Scalar>>(p + offset + out * in, out); }
  [[nodiscard]] auto weight(Scalar* p) const { return Eigen::Map<Matrix<Scalar>>(p + offset, out, in); }
  [[nodiscard]] auto bias(Scalar* p) const { return Eigen::Map<Vector<Scalar>>(p + offset + out * in, out); }

  /// y (out x B) = W x + b for x (in x B).
  void forward(const Scalar* p, const ConstMatrixRef<Scalar>& x, MatrixRef<Scalar> y) const {
    y.noalias() = weight(p) * x;
    y.colwise() += bias(p);
  }

  /// Writes dL/dW, dL/db into g (overwriting) and, if dx is given, dL/dx = W^T dy.
  void backward(const Scalar* p, Scalar* g, const ConstMatrixRef<Scalar>& x, const ConstMatrixRef<Scalar>& dy,
                MatrixRef<Scalar>* dx) const {
    if (g != nullptr) {
      weight(g).noalias() = dy * x.transpose();
      bias(g) = dy.rowwise().sum();
    }
    if (dx != nullptr) dx->noalias() = weight(p).transpose() * dy;
  }
};

/// max(x, 0). Stateless; backward reads the forward output.
struct ReLU {
  template <class Scalar>
  static void forward(const ConstMatrixRef<Scalar>& x, MatrixRef<Scalar> y) {
    y = x.cwiseMax(Scalar(0));
  }
  /// dx = dy where y > 0, else 0 (dx may alias dy).
  template <class Scalar>
  static void backward(const ConstMatrixRef<Scalar>& y, const ConstMatrixRef<Scalar>& dy, MatrixRef<Scalar> dx) {
    // A plain loop over contiguous columns: the compiler turns it into compare-and-mask SIMD,
    // which Eigen's select() does not (it was 30% of an update).
    for (Index j = 0; j < y.cols(); ++j) {
      const Scalar* yj = y.col(j).data();
      const Scalar* dyj = dy.col(j).data();
      Scalar* dxj = dx.col(j).data();
      for (Index i = 0; i < y.rows(); ++i) dxj[i] = yj[i] > Scalar(0) ? dyj[i] : Scalar(0);
    }
  }
};

/// tanh(x). Stateless; backward reads the forward output.
struct Tanh {
  template <class Scalar>
  static void forward(const ConstMatrixRef<Scalar>& x, MatrixRef<Scalar> y) {
    y = x.array().tanh().matrix();
  }
  /// dx = dy (1 - y^2) (dx may alias dy).
  template <class Scalar>
  static void backward(const ConstMatrixRef<Scalar>& y, const ConstMatrixRef<Scalar>& dy, MatrixRef<Scalar> dx) {
    dx = (dy.array() * (Scalar(1) - y.array().square())).matrix();
  }
};

/// Per-sample normalisation over features with a learned gain (1) and bias (0), as torch.nn.LayerNorm.
template <class Scalar>
struct LayerNorm {
  Index dim = 0;
  Index offset = 0;  ///< gain (dim) then bias (dim) in the flat parameter vector
  Scalar eps = Scalar(1e-5);
  Vector<Scalar> mean;  ///< per-sample statistics of the last forward (max batch)
  Vector<Scalar> rstd;

  LayerNorm() = default;
  LayerNorm(Index dim_, Index offset_, Index max_batch) : dim(dim_), offset(offset_), mean(max_batch), rstd(max_batch) {}

  [[nodiscard]] Index num_params() const { return 2 * dim; }
  [[nodiscard]] auto gain(const Scalar* p) const { return Eigen::Map<const Vector<Scalar>>(p + offset, dim); }
  [[nodiscard]] auto shift(const Scalar* p) const { return Eigen::Map<const Vector<Scalar>>(p + offset + dim, dim); }
  [[nodiscard]] auto gain(Scalar* p) const { return Eigen::Map<Vector<Scalar>>(p + offset, dim); }
  [[nodiscard]] auto shift(Scalar* p) const { return Eigen::Map<Vector<Scalar>>(p + offset + dim, dim); }

  void forward(const Scalar* p, const ConstMatrixRef<Scalar>& x, MatrixRef<Scalar> y) {
    const auto g = gain(p);
    const auto b = shift(p);
    for (Index j = 0; j < x.cols(); ++j) {
      const Scalar mu = x.col(j).mean();
      const Scalar var = (x.col(j).array() - mu).square().mean();
      const Scalar r = Scalar(1) / std::sqrt(var + eps);
      mean[j] = mu;
      rstd[j] = r;
      y.col(j) = ((x.col(j).array() - mu) * r * g.array() + b.array()).matrix();
    }
  }

  /// Gradients of gain and bias into g (overwriting, if given) and dx from dy (dx may alias dy).
  void backward(const Scalar* p, Scalar* g, const ConstMatrixRef<Scalar>& x, const ConstMatrixRef<Scalar>& dy,
                MatrixRef<Scalar> dx) const {
    const auto gamma = gain(p);
    if (g != nullptr) {
      auto dg = gain(g);
      auto db = shift(g);
      dg.setZero();
      db.setZero();
      for (Index j = 0; j < x.cols(); ++j) {
        dg.array() += dy.col(j).array() * (x.col(j).array() - mean[j]) * rstd[j];
        db += dy.col(j);
      }
    }
    const Scalar n = static_cast<Scalar>(dim);
    for (Index j = 0; j < x.cols(); ++j) {
      const Scalar mu = mean[j];
      const Scalar r = rstd[j];
      // dxhat = dy * gamma; dx = r/n (n dxhat - sum(dxhat) - xhat sum(dxhat xhat))
      Scalar sum_d = 0;
      Scalar sum_dx = 0;
      for (Index i = 0; i < dim; ++i) {
        const Scalar dxhat = dy(i, j) * gamma[i];
        sum_d += dxhat;
        sum_dx += dxhat * (x(i, j) - mu) * r;
      }
      for (Index i = 0; i < dim; ++i) {
        const Scalar dxhat = dy(i, j) * gamma[i];
        const Scalar xhat = (x(i, j) - mu) * r;
        dx(i, j) = r / n * (n * dxhat - sum_d - xhat * sum_dx);
      }
    }
  }
};

/// Fills W (rows x cols) with a random orthogonal matrix, as torch.nn.init.orthogonal_ (gain 1).
template <class Scalar, class Derived>
void orthogonal_init(Eigen::MatrixBase<Derived>& w, Rng& rng, double gain = 1.0) {
  const Index rows = w.rows();
  const Index cols = w.cols();
  const bool transpose = rows < cols;
  const Index m = transpose ? cols : rows;
  const Index n = transpose ? rows : cols;
  Eigen::MatrixXd a(m, n);
  for (Index j = 0; j < n; ++j)
    for (Index i = 0; i < m; ++i) a(i, j) = rng.normal();
  // Gram-Schmidt (each column orthogonalised twice for accuracy) gives the QR factor whose R has
  // a positive diagonal: the matrix torch obtains by multiplying Q by sign(diag(R)).
  Eigen::MatrixXd q = a;
  for (Index j = 0; j < n; ++j) {
    for (int pass = 0; pass < 2; ++pass)
      for (Index k = 0; k < j; ++k) q.col(j) -= q.col(k).dot(q.col(j)) * q.col(k);
    q.col(j).normalize();
  }
  q *= gain;
  if (transpose)
    w = q.transpose().cast<Scalar>();
  else
    w = q.cast<Scalar>();
}

/// The shape of a multilayer perceptron: Linear (LayerNorm) ReLU ... Linear (Tanh).
struct MlpSpec {
  Index input = 0;
  Index output = 0;
  std::vector<Index> hidden;  ///< widths of the hidden layers, e.g. {64, 64}
  bool layer_norm = false;    ///< LayerNorm after each hidden Linear, before the ReLU
  bool tanh_output = false;   ///< squash the output to (-1, 1)
};

/// An MLP with preallocated activations for a maximum batch. Fill input(B), call forward(B),
/// read output(B); backward(dy, B) writes parameter gradients and the input gradient.
template <class Scalar>
class Mlp {
 public:
  Mlp() = default;

  Mlp(const MlpSpec& spec, Index max_batch, Rng& rng) : spec_(spec), max_batch_(max_batch) {
    if (spec.input <= 0 || spec.output <= 0 || max_batch <= 0)
      throw PolicyError("Mlp: input, output and max_batch must be positive (got input " + std::to_string(spec.input) +
                        ", output " + std::to_string(spec.output) + ", max_batch " + std::to_string(max_batch) + ")");
    Index in = spec.input;
    Index offset = 0;
    Index widest = spec.input;
    std::vector<Index> widths = spec.hidden;
    widths.push_back(spec.output);
    for (std::size_t i = 0; i < widths.size(); ++i) {
      if (widths[i] <= 0) throw PolicyError("Mlp: hidden width " + std::to_string(widths[i]) + " is not positive");
      linears_.push_back(Linear<Scalar>{in, widths[i], offset});
      offset += linears_.back().num_params();
      const bool hidden_layer = i + 1 < widths.size();
      if (hidden_layer && spec.layer_norm) {
        norms_.emplace_back(widths[i], offset, max_batch);
        offset += norms_.back().num_params();
      }
      pre_.emplace_back(widths[i], max_batch);
      normed_.emplace_back(hidden_layer && spec.layer_norm ? widths[i] : 0, hidden_layer && spec.layer_norm ? max_batch : 0);
      act_.emplace_back(widths[i], max_batch);
      widest = std::max(widest, widths[i]);
      in = widths[i];
    }
    params_ = Vector<Scalar>::Zero(offset);
    grads_ = Vector<Scalar>::Zero(offset);
    input_ = Matrix<Scalar>::Zero(spec.input, max_batch);
    input_grad_ = Matrix<Scalar>::Zero(spec.input, max_batch);
    scratch_[0] = Matrix<Scalar>::Zero(widest, max_batch);
    scratch_[1] = Matrix<Scalar>::Zero(widest, max_batch);
    for (const auto& l : linears_) {
      auto w = l.weight(params_.data());
      orthogonal_init<Scalar>(w, rng);
    }
    for (const auto& ln : norms_) ln.gain(params_.data()).setOnes();
    for (auto& m : pre_) m.setZero();
    for (auto& m : act_) m.setZero();
    for (auto& m : normed_) m.setZero();
  }

  /// Zeroes the output layer's weights (its biases start at zero): the network outputs 0 (tanh(0)
  /// with a tanh output) for every input until it is trained. The output layer's gradient is the
  /// hidden activations times the output's, so it learns from the first update.
  void zero_output_layer() { linears_.back().weight(params_.data()).setZero(); }

  [[nodiscard]] const MlpSpec& spec() const { return spec_; }
  [[nodiscard]] Index max_batch() const { return max_batch_; }
  [[nodiscard]] Index num_params() const { return params_.size(); }
  [[nodiscard]] Vector<Scalar>& params() { return params_; }
  [[nodiscard]] const Vector<Scalar>& params() const { return params_; }
  [[nodiscard]] Vector<Scalar>& grads() { return grads_; }
  [[nodiscard]] const Vector<Scalar>& grads() const { return grads_; }
  [[nodiscard]] const std::vector<Linear<Scalar>>& linears() const { return linears_; }

  /// The input buffer's first `batch` columns, to be filled before forward(batch).
  [[nodiscard]] auto input(Index batch) { return input_.leftCols(batch); }
  [[nodiscard]] auto output(Index batch) const { return act_.back().leftCols(batch); }
  /// dL/dinput of the last backward(..., input_grad = true).
  [[nodiscard]] auto input_grad(Index batch) const { return input_grad_.leftCols(batch); }

  /// Runs the network on input(batch).
  void forward(Index batch) {
    assert(batch > 0 && batch <= max_batch_);
    const Scalar* p = params_.data();
    std::size_t ln = 0;
    for (std::size_t i = 0; i < linears_.size(); ++i) {
      const bool hidden_layer = i + 1 < linears_.size();
      auto x = i == 0 ? input_.leftCols(batch) : act_[i - 1].leftCols(batch);
      linears_[i].forward(p, x, pre_[i].leftCols(batch));
      if (hidden_layer) {
        if (spec_.layer_norm) {
          norms_[ln].forward(p, pre_[i].leftCols(batch), normed_[i].leftCols(batch));
          ReLU::forward<Scalar>(normed_[i].leftCols(batch), act_[i].leftCols(batch));
          ++ln;
        } else {
          ReLU::forward<Scalar>(pre_[i].leftCols(batch), act_[i].leftCols(batch));
        }
      } else if (spec_.tanh_output) {
        Tanh::forward<Scalar>(pre_[i].leftCols(batch), act_[i].leftCols(batch));
      } else {
        act_[i].leftCols(batch) = pre_[i].leftCols(batch);
      }
    }
  }

  /// Copies x (input x batch) into the input buffer and runs forward.
  template <class Derived>
  void forward(const Eigen::MatrixBase<Derived>& x) {
    input_.leftCols(x.cols()) = x;
    forward(x.cols());
  }

  /// Back-propagates dy = dL/doutput (output x batch) from the last forward(batch).
  /// param_grads: overwrite grads() (false skips the weight products, e.g. for a frozen critic).
  /// input_grad: write input_grad(batch).
  template <class Derived>
  void backward(const Eigen::MatrixBase<Derived>& dy, bool param_grads = true, bool input_grad = false) {
    const Index batch = dy.cols();
    assert(batch > 0 && batch <= max_batch_ && dy.rows() == spec_.output);
    const Scalar* p = params_.data();
    Scalar* g = param_grads ? grads_.data() : nullptr;
    int cur = 0;
    const std::size_t last = linears_.size() - 1;
    auto d = scratch_[cur].topLeftCorner(spec_.output, batch);
    if (spec_.tanh_output)
      Tanh::backward<Scalar>(act_[last].leftCols(batch), dy, d);
    else
      d = dy;
    std::size_t ln = norms_.size();
    for (std::size_t i = last + 1; i-- > 0;) {
      const Linear<Scalar>& l = linears_[i];
      auto dpre = scratch_[cur].topLeftCorner(l.out, batch);
      auto x = i == 0 ? input_.leftCols(batch) : act_[i - 1].leftCols(batch);
      if (i == 0) {
        if (input_grad) {
          MatrixRef<Scalar> dx = input_grad_.leftCols(batch);
          l.backward(p, g, x, dpre, &dx);
        } else {
          l.backward(p, g, x, dpre, nullptr);
        }
        break;
      }
      MatrixRef<Scalar> dx = scratch_[1 - cur].topLeftCorner(l.in, batch);
      l.backward(p, g, x, dpre, &dx);
      cur = 1 - cur;
      // Through the hidden activation of layer i - 1 (and its LayerNorm).
      auto dz = scratch_[cur].topLeftCorner(l.in, batch);
      ReLU::backward<Scalar>(act_[i - 1].leftCols(batch), dz, dz);
      if (spec_.layer_norm) {
        --ln;
        norms_[ln].backward(p, g, pre_[i - 1].leftCols(batch), dz, dz);
      }
    }
  }

 private:
  MlpSpec spec_;
  Index max_batch_ = 0;
  std::vector<Linear<Scalar>> linears_;
  std::vector<LayerNorm<Scalar>> norms_;
  Vector<Scalar> params_;
  Vector<Scalar> grads_;
  Matrix<Scalar> input_;
  Matrix<Scalar> input_grad_;
  std::vector<Matrix<Scalar>> pre_;     ///< Linear outputs
  std::vector<Matrix<Scalar>> normed_;  ///< LayerNorm outputs (empty without layer_norm)
  std::vector<Matrix<Scalar>> act_;     ///< activations (the last one is the output)
  Matrix<Scalar> scratch_[2];
};

/// Adam (Kingma & Ba) over one flat parameter vector, with PyTorch's bias-correction formula.
template <class Scalar>
struct Adam {
  double lr = 1e-4;
  double beta1 = 0.9;
  double beta2 = 0.999;
  double eps = 1e-8;
  Vector<Scalar> m;  ///< first moment
  Vector<Scalar> v;  ///< second moment
  std::int64_t steps = 0;

  Adam() = default;
  Adam(Index n, double lr_) : lr(lr_), m(Vector<Scalar>::Zero(n)), v(Vector<Scalar>::Zero(n)) {}

  /// One step: p -= lr / (1 - b1^t) * m / (sqrt(v) / sqrt(1 - b2^t) + eps).
  void step(Vector<Scalar>& params, const Vector<Scalar>& grads) {
    ++steps;
    const double bc1 = 1.0 - std::pow(beta1, static_cast<double>(steps));
    const double bc2 = 1.0 - std::pow(beta2, static_cast<double>(steps));
    const auto step_size = static_cast<Scalar>(lr / bc1);
    const auto inv_sqrt_bc2 = static_cast<Scalar>(1.0 / std::sqrt(bc2));
    const auto b1 = static_cast<Scalar>(beta1);
    const auto b2 = static_cast<Scalar>(beta2);
    const auto e = static_cast<Scalar>(eps);
    m.array() = b1 * m.array() + (Scalar(1) - b1) * grads.array();
    v.array() = b2 * v.array() + (Scalar(1) - b2) * grads.array().square();
    params.array() -= step_size * m.array() / (v.array().sqrt() * inv_sqrt_bc2 + e);
  }

  /// The moments and the step count under `name` (name.m, name.v, name.steps).
  void save(CheckpointWriter& w, const std::string& name) const {
    w.matrix(name + ".m", m);
    w.matrix(name + ".v", v);
    w.value(name + ".steps", steps);
  }
  /// Reads what save() wrote; the moments must have this optimiser's size.
  void load(CheckpointReader& r, const std::string& name) {
    const Index size = m.size();
    r.matrix(name + ".m", m, size, 1);
    r.matrix(name + ".v", v, size, 1);
    steps = r.value<std::int64_t>(name + ".steps");
    if (steps < 0) throw r.error(name + ".steps", "is " + std::to_string(steps) + ", negative");
  }
};

/// target <- tau * source + (1 - tau) * target (Polyak averaging of a target network).
template <class Scalar>
void soft_update(Vector<Scalar>& target, const Vector<Scalar>& source, double tau) {
  const auto t = static_cast<Scalar>(tau);
  target.array() = t * source.array() + (Scalar(1) - t) * target.array();
}

}  // namespace hudor::policy::nn
