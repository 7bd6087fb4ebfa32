#pragma once
// Experience replay for off-policy learning: a fixed-capacity ring of transitions, n-step
// returns that stop at episode ends, seeded sampling, and running observation statistics.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>

#include <Eigen/Core>

#include "hudor/policy/checkpoint.hpp"
#include "hudor/policy/error.hpp"
#include "hudor/policy/network.hpp"
#include "hudor/policy/rng.hpp"

namespace hudor::policy {

/// Per-feature running mean and standard deviation (Welford, in double), used to z-score
/// observations: (x - mean) / std, with features of zero spread only centred.
template <class Scalar>
class RunningStats {
 public:
  RunningStats() = default;
  explicit RunningStats(Eigen::Index dim)
      : mean_(Eigen::VectorXd::Zero(dim)), m2_(Eigen::VectorXd::Zero(dim)), shift_(nn::Vector<Scalar>::Zero(dim)),
        scale_(nn::Vector<Scalar>::Ones(dim)) {}

  template <class Derived>
  void update(const Eigen::MatrixBase<Derived>& x) {
    ++count_;
    const double n = static_cast<double>(count_);
    for (Eigen::Index i = 0; i < mean_.size(); ++i) {
      const double xi = static_cast<double>(x[i]);
      const double delta = xi - mean_[i];
      mean_[i] += delta / n;
      m2_[i] += delta * (xi - mean_[i]);
    }
    refresh();
  }

  /// out = (x - mean) * scale. Allocation-free; x and out may be the same column.
  template <class In, class Out>
  void normalize(const Eigen::MatrixBase<In>& x, Eigen::MatrixBase<Out> const& out) const {
    const_cast<Eigen::MatrixBase<Out>&>(out) = ((x.array() - shift_.array()) * scale_.array()).matrix();
  }

  /// out = x / scale + mean, the inverse of normalize(). Allocation-free.
  template <class In, class Out>
  void denormalize(const Eigen::MatrixBase<In>& x, Eigen::MatrixBase<Out> const& out) const {
    const_cast<Eigen::MatrixBase<Out>&>(out) = (x.array() / scale_.array() + shift_.array()).matrix();
  }

  [[nodiscard]] std::int64_t count() const { return count_; }
  [[nodiscard]] const Eigen::VectorXd& mean() const { return mean_; }
  /// Population standard deviation per feature.
  [[nodiscard]] Eigen::VectorXd stddev() const {
    if (count_ == 0) return Eigen::VectorXd::Zero(mean_.size());
    return (m2_ / static_cast<double>(count_)).cwiseSqrt();
  }

  void save(CheckpointWriter& w, const std::string& name) const {
    w.value(name + ".count", count_);
    w.matrix(name + ".mean", mean_);
    w.matrix(name + ".m2", m2_);
  }
  void load(CheckpointReader& r, const std::string& name) {
    count_ = r.value<std::int64_t>(name + ".count");
    r.matrix(name + ".mean", mean_, mean_.size(), 1);
    r.matrix(name + ".m2", m2_, mean_.size(), 1);
    refresh();
  }

 private:
  // Allocation-free: observe() calls it on the control loop's thread.
  void refresh() {
    for (Eigen::Index i = 0; i < mean_.size(); ++i) {
      const double sd = count_ > 0 ? std::sqrt(m2_[i] / static_cast<double>(count_)) : 0.0;
      shift_[i] = static_cast<Scalar>(mean_[i]);
      scale_[i] = sd > 1e-8 ? static_cast<Scalar>(1.0 / sd) : Scalar(1);
    }
  }

  std::int64_t count_ = 0;
  Eigen::VectorXd mean_;
  Eigen::VectorXd m2_;
  nn::Vector<Scalar> shift_;
  nn::Vector<Scalar> scale_;
};

/// A sampled minibatch, one sample per column; preallocated for a maximum batch.
template <class Scalar>
struct ReplayBatch {
  nn::Matrix<Scalar> obs;       ///< obs_dim x B, normalised if statistics were given
  nn::Matrix<Scalar> action;    ///< action_dim x B
  nn::Matrix<Scalar> reward;    ///< 1 x B: sum_k gamma^k r_{t+k}
  nn::Matrix<Scalar> discount;  ///< 1 x B: gamma^m, or 0 if the episode terminated within the window
  nn::Matrix<Scalar> next_obs;  ///< obs_dim x B: the observation to bootstrap from
  Eigen::Index size = 0;

  ReplayBatch() = default;
  ReplayBatch(Eigen::Index obs_dim, Eigen::Index action_dim, Eigen::Index max_batch)
      : obs(nn::Matrix<Scalar>::Zero(obs_dim, max_batch)), action(nn::Matrix<Scalar>::Zero(action_dim, max_batch)),
        reward(nn::Matrix<Scalar>::Zero(1, max_batch)), discount(nn::Matrix<Scalar>::Zero(1, max_batch)),
        next_obs(nn::Matrix<Scalar>::Zero(obs_dim, max_batch)) {}
};

/// The n-step return starting at one stored transition.
struct NStepReturn {
  double reward = 0.0;    ///< sum_{k<m} gamma^k r_{t+k}
  double discount = 0.0;  ///< gamma^m, or 0 if a terminal step lies in the window
  Eigen::Index last = 0;  ///< logical index of the window's last transition (its next_obs bootstraps)
  int steps = 0;          ///< m: n, or fewer when the episode ends first
};

/// A ring of transitions (obs, action, reward, next_obs, terminal, episode_end). Logical index 0
/// is the oldest stored transition. The n-step window from t runs to t + n - 1 or to the end of
/// t's episode, whichever comes first; the last n - 1 transitions of an unfinished episode are not
/// sampled until their window is complete.
template <class Scalar>
class ReplayBuffer {
 public:
  ReplayBuffer() = default;
  ReplayBuffer(Eigen::Index obs_dim, Eigen::Index action_dim, Eigen::Index capacity, int nstep, double gamma)
      : obs_dim_(obs_dim), action_dim_(action_dim), capacity_(capacity), nstep_(nstep), gamma_(gamma) {
    if (obs_dim <= 0 || action_dim <= 0) throw PolicyError("ReplayBuffer: obs_dim and action_dim must be positive");
    if (capacity <= 0) throw PolicyError("ReplayBuffer: capacity " + std::to_string(capacity) + " must be positive");
    if (nstep < 1) throw PolicyError("ReplayBuffer: nstep " + std::to_string(nstep) + " must be at least 1");
    if (!(gamma >= 0.0 && gamma <= 1.0)) throw PolicyError("ReplayBuffer: gamma " + std::to_string(gamma) + " is outside [0, 1]");
    obs_ = nn::Matrix<Scalar>::Zero(obs_dim, capacity);
    next_obs_ = nn::Matrix<Scalar>::Zero(obs_dim, capacity);
    action_ = nn::Matrix<Scalar>::Zero(action_dim, capacity);
    reward_ = nn::Vector<Scalar>::Zero(capacity);
    flags_ = Eigen::Matrix<std::uint8_t, Eigen::Dynamic, 1>::Zero(capacity);
  }

  static constexpr std::uint8_t k_terminal = 1;     ///< no bootstrapping past this step
  static constexpr std::uint8_t k_episode_end = 2;  ///< the episode ended (terminal or time limit)

  /// Stores one transition; with a full ring the oldest is overwritten.
  template <class O, class A, class N>
  void add(const Eigen::MatrixBase<O>& obs, const Eigen::MatrixBase<A>& action, Scalar reward,
           const Eigen::MatrixBase<N>& next_obs, bool terminal, bool episode_end) {
    obs_.col(head_) = obs;
    // Element by element: Eigen's packet path of a column copy from a fixed 2-vector, a path the size
    // never takes, draws GCC 12's -Warray-bounds where observe() is inlined into a caller.
    for (Eigen::Index i = 0; i < action_.rows(); ++i) action_(i, head_) = action(i);
    reward_[head_] = reward;
    next_obs_.col(head_) = next_obs;
    flags_[head_] = static_cast<std::uint8_t>((terminal ? k_terminal : 0) | (terminal || episode_end ? k_episode_end : 0));
    head_ = (head_ + 1) % capacity_;
    size_ = std::min(size_ + 1, capacity_);
    ongoing_ = (terminal || episode_end) ? 0 : std::min(ongoing_ + 1, capacity_);
  }

  [[nodiscard]] Eigen::Index size() const { return size_; }
  [[nodiscard]] Eigen::Index capacity() const { return capacity_; }
  [[nodiscard]] int nstep() const { return nstep_; }
  [[nodiscard]] double gamma() const { return gamma_; }
  /// Transitions whose n-step window is complete: logical indices [0, num_sampleable()).
  [[nodiscard]] Eigen::Index num_sampleable() const {
    return size_ - std::min<Eigen::Index>(std::min<Eigen::Index>(ongoing_, nstep_ - 1), size_);
  }

  [[nodiscard]] Eigen::Index physical(Eigen::Index logical) const {
    return (head_ - size_ + logical + capacity_) % capacity_;
  }
  [[nodiscard]] auto obs(Eigen::Index logical) const { return obs_.col(physical(logical)); }
  [[nodiscard]] auto next_obs(Eigen::Index logical) const { return next_obs_.col(physical(logical)); }
  [[nodiscard]] auto action(Eigen::Index logical) const { return action_.col(physical(logical)); }
  [[nodiscard]] Scalar reward(Eigen::Index logical) const { return reward_[physical(logical)]; }

  /// The n-step return from logical index t (t < num_sampleable()).
  [[nodiscard]] NStepReturn nstep_return(Eigen::Index t) const {
    NStepReturn out;
    double g = 1.0;
    for (int k = 0; k < nstep_; ++k) {
      const Eigen::Index p = physical(t + k);
      out.reward += g * static_cast<double>(reward_[p]);
      g *= gamma_;
      out.last = t + k;
      out.steps = k + 1;
      if ((flags_[p] & k_terminal) != 0) {
        g = 0.0;
        break;
      }
      if ((flags_[p] & k_episode_end) != 0 || t + k + 1 >= size_) break;
    }
    out.discount = g;
    return out;
  }

  /// Draws `batch` windows uniformly (with replacement) into out; normalises observations with
  /// `stats` if given. Needs num_sampleable() > 0. Allocation-free.
  void sample(Rng& rng, Eigen::Index batch, ReplayBatch<Scalar>& out, const RunningStats<Scalar>* stats) const {
    const auto n = static_cast<std::uint64_t>(num_sampleable());
    assert(n > 0 && batch <= out.obs.cols());
    for (Eigen::Index b = 0; b < batch; ++b) {
      const auto t = static_cast<Eigen::Index>(rng.below(n));
      const NStepReturn ret = nstep_return(t);
      const Eigen::Index p = physical(t);
      const Eigen::Index q = physical(ret.last);
      if (stats != nullptr) {
        stats->normalize(obs_.col(p), out.obs.col(b));
        stats->normalize(next_obs_.col(q), out.next_obs.col(b));
      } else {
        out.obs.col(b) = obs_.col(p);
        out.next_obs.col(b) = next_obs_.col(q);
      }
      out.action.col(b) = action_.col(p);
      out.reward(0, b) = static_cast<Scalar>(ret.reward);
      out.discount(0, b) = static_cast<Scalar>(ret.discount);
    }
    out.size = batch;
  }

  /// Writes the stored transitions (only the filled part of the ring).
  void save(CheckpointWriter& w, const std::string& name) const {
    w.value(name + ".capacity", static_cast<std::int64_t>(capacity_));
    w.value(name + ".size", static_cast<std::int64_t>(size_));
    w.value(name + ".head", static_cast<std::int64_t>(head_));
    w.value(name + ".ongoing", static_cast<std::int64_t>(ongoing_));
    // Until the ring wraps the data sit in columns [0, size); after, every column is used.
    w.matrix(name + ".obs", obs_.leftCols(size_));
    w.matrix(name + ".action", action_.leftCols(size_));
    w.matrix(name + ".reward", reward_.head(size_));
    w.matrix(name + ".next_obs", next_obs_.leftCols(size_));
    w.matrix(name + ".flags", flags_.head(size_));
  }
  void load(CheckpointReader& r, const std::string& name) {
    r.expect(name + ".capacity", static_cast<std::int64_t>(capacity_));
    const auto size = r.value<std::int64_t>(name + ".size");
    const auto head = r.value<std::int64_t>(name + ".head");
    const auto ongoing = r.value<std::int64_t>(name + ".ongoing");
    if (size < 0 || size > capacity_) throw r.error(name + ".size", "is " + std::to_string(size) + ", outside [0, capacity]");
    if (head < 0 || head >= capacity_ || (size < capacity_ && head != size))
      throw r.error(name + ".head", "is " + std::to_string(head) + ", inconsistent with size " + std::to_string(size));
    if (ongoing < 0 || ongoing > size) throw r.error(name + ".ongoing", "is " + std::to_string(ongoing) + ", outside [0, size]");
    nn::Matrix<Scalar> m;
    r.matrix(name + ".obs", m, obs_dim_, size);
    obs_.leftCols(size) = m;
    r.matrix(name + ".action", m, action_dim_, size);
    action_.leftCols(size) = m;
    nn::Vector<Scalar> v;
    r.matrix(name + ".reward", v, size, 1);
    reward_.head(size) = v;
    r.matrix(name + ".next_obs", m, obs_dim_, size);
    next_obs_.leftCols(size) = m;
    Eigen::Matrix<std::uint8_t, Eigen::Dynamic, 1> f;
    r.matrix(name + ".flags", f, size, 1);
    flags_.head(size) = f;
    size_ = size;
    head_ = head;
    ongoing_ = ongoing;
  }

 private:
  Eigen::Index obs_dim_ = 0;
  Eigen::Index action_dim_ = 0;
  Eigen::Index capacity_ = 0;
  int nstep_ = 1;
  double gamma_ = 0.99;
  nn::Matrix<Scalar> obs_;
  nn::Matrix<Scalar> next_obs_;
  nn::Matrix<Scalar> action_;
  nn::Vector<Scalar> reward_;
  Eigen::Matrix<std::uint8_t, Eigen::Dynamic, 1> flags_;
  Eigen::Index head_ = 0;
  Eigen::Index size_ = 0;
  Eigen::Index ongoing_ = 0;  ///< transitions stored since the last episode end
};

}  // namespace hudor::policy
