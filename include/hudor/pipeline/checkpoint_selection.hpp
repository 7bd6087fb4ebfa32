#pragma once
// Which policy of a training run to keep: the one at the end of the best stretch of learning, by
// the run's own training rewards (never by the task's success measure, which a real robot does not
// have, nor by evaluation starts). Residual RL on these tasks can learn a task and then lose it
// late in a run (docs/results.md); the policy at the end of the window of `window` learning
// episodes with the highest mean training reward is the one a user would keep. With validation
// (ValidationSelector), the kept policy is instead the one whose deterministic episodes on a fixed
// set of validation starts (never the evaluation's) scored the highest mean reward: the training
// rewards are of exploring episodes, and a window of them can be high while the policy's own
// actions are not (docs/results.md).

#include <cmath>
#include <deque>
#include <string>

#include "hudor/pipeline/error.hpp"

namespace hudor::pipeline {

class RewardWindowSelector {
 public:
  /// Learning episodes are those after `explore_episodes`; `window` of them make one mean.
  RewardWindowSelector(int explore_episodes, int window) : explore_episodes_(explore_episodes), window_(window) {
    if (explore_episodes < 0) throw PipelineError("RewardWindowSelector: explore_episodes = " + std::to_string(explore_episodes) + " is negative");
    if (window < 1) throw PipelineError("RewardWindowSelector: window = " + std::to_string(window) + " is below 1");
  }

  /// Adds episode `episode`'s (1-based, in order) training reward; true when the mean over the
  /// last `window` learning episodes, ending here, is the best so far (keep this policy now).
  bool add(int episode, double reward) {
    if (episode != last_episode_ + 1)
      throw PipelineError("RewardWindowSelector: episode " + std::to_string(episode) + " after episode " + std::to_string(last_episode_));
    if (!std::isfinite(reward)) throw PipelineError("RewardWindowSelector: episode " + std::to_string(episode) + " has a non-finite reward");
    last_episode_ = episode;
    if (episode <= explore_episodes_) return false;
    recent_.push_back(reward);
    sum_ += reward;
    if (static_cast<int>(recent_.size()) > window_) {
      sum_ -= recent_.front();
      recent_.pop_front();
    }
    if (static_cast<int>(recent_.size()) < window_) return false;
    const double mean = sum_ / window_;
    if (best_episode_ > 0 && !(mean > best_mean_)) return false;
    best_mean_ = mean;
    best_episode_ = episode;
    return true;
  }

  /// The episode whose policy is the best so far (0: no full window yet) and its window's mean.
  [[nodiscard]] int best_episode() const { return best_episode_; }
  [[nodiscard]] double best_mean() const { return best_mean_; }
  [[nodiscard]] int window() const { return window_; }

 private:
  int explore_episodes_;
  int window_;
  int last_episode_ = 0;
  std::deque<double> recent_;
  double sum_ = 0.0;
  int best_episode_ = 0;
  double best_mean_ = 0.0;
};

/// When to validate a run's policy and which validated policy to keep: at the end of the exploring
/// episodes (the policy before any update: with a zero-initialised actor the run's base alone) and
/// every `every` learning episodes after it (episode - explore_episodes a non-negative multiple of
/// every, episode >= 1), the policy plays its mean action on the validation starts, and the one
/// with the highest mean reward is kept, so a learned policy is kept only where it beats the
/// untrained one there.
class ValidationSelector {
 public:
  ValidationSelector(int explore_episodes, int every) : explore_episodes_(explore_episodes), every_(every) {
    if (explore_episodes < 0) throw PipelineError("ValidationSelector: explore_episodes = " + std::to_string(explore_episodes) + " is negative");
    if (every < 1) throw PipelineError("ValidationSelector: every = " + std::to_string(every) + " is below 1");
  }

  /// Whether the policy after episode `episode` (1-based) is validated.
  [[nodiscard]] bool due(int episode) const { return episode >= 1 && episode >= explore_episodes_ && (episode - explore_episodes_) % every_ == 0; }
  /// How many validations are due after episode `episode` up to and including `last`.
  [[nodiscard]] int due_between(int episode, int last) const {
    // Validations due in [1, e]: those at explore_episodes + k every, k >= 0, that are >= 1.
    const auto validated_by = [&](int e) {
      const int first = explore_episodes_ > 0 ? explore_episodes_ : every_;
      return e >= first ? (e - first) / every_ + 1 : 0;
    };
    return last > episode ? validated_by(last) - validated_by(episode) : 0;
  }

  /// Adds the mean validation reward of the policy after episode `episode` (a due one, in
  /// increasing order); true when it is the best so far (keep this policy now).
  bool add(int episode, double mean_reward) {
    if (!due(episode) || episode <= last_episode_)
      throw PipelineError("ValidationSelector: episode " + std::to_string(episode) + " is not the next validation after episode " +
                          std::to_string(last_episode_) + " (every " + std::to_string(every_) + " after " + std::to_string(explore_episodes_) + ")");
    if (!std::isfinite(mean_reward)) throw PipelineError("ValidationSelector: episode " + std::to_string(episode) + " has a non-finite validation reward");
    last_episode_ = episode;
    if (best_episode_ > 0 && !(mean_reward > best_mean_)) return false;
    best_mean_ = mean_reward;
    best_episode_ = episode;
    return true;
  }

  /// The episode whose policy is the best so far (0: none validated yet) and its mean reward.
  [[nodiscard]] int best_episode() const { return best_episode_; }
  [[nodiscard]] double best_mean() const { return best_mean_; }
  [[nodiscard]] int every() const { return every_; }

 private:
  int explore_episodes_;
  int every_;
  int last_episode_ = 0;
  int best_episode_ = 0;
  double best_mean_ = 0.0;
};

}  // namespace hudor::pipeline
