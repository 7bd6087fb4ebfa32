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
#include <optional>
#include <string>
#include <vector>

#include "hudor/core/statistics.hpp"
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

/// How a validation replaces the kept policy. highest_mean: a policy whose mean validation reward
/// is above the kept one's. significant_gain: also, its rewards beat those of the first validated
/// policy (the untrained one, with a base correction the base alone) on the same starts by a
/// one-sided paired t test at 95 %, so that a learned policy replaces the base only on a gain the
/// validation's own spread does not explain (docs/sim_tasks_gap.md, deviation 22).
enum class ValidationRule { highest_mean, significant_gain };

[[nodiscard]] inline const char* validation_rule_name(ValidationRule r) { return r == ValidationRule::significant_gain ? "significant_gain" : "highest_mean"; }
[[nodiscard]] inline std::optional<ValidationRule> parse_validation_rule(const std::string& name) {
  if (name == "highest_mean") return ValidationRule::highest_mean;
  if (name == "significant_gain") return ValidationRule::significant_gain;
  return std::nullopt;
}

/// The paired test's confidence (ValidationRule::significant_gain).
inline constexpr double k_validation_confidence = 0.95;

/// When to validate a run's policy and which validated policy to keep: at the end of the exploring
/// episodes (the policy before any update: with a zero-initialised actor the run's base alone) and
/// every `every` learning episodes after it (episode - explore_episodes a non-negative multiple of
/// every, episode >= 1), the policy plays its mean action on the validation starts, and the one
/// with the highest mean reward (by `rule`) is kept, so a learned policy is kept only where it
/// beats the untrained one there.
class ValidationSelector {
 public:
  ValidationSelector(int explore_episodes, int every, ValidationRule rule = ValidationRule::highest_mean)
      : explore_episodes_(explore_episodes), every_(every), rule_(rule) {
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

  /// Adds the validation rewards (one per validation start, in the starts' order, the same starts
  /// every time) of the policy after episode `episode` (a due one, in increasing order); true when
  /// it is the policy to keep now.
  bool add(int episode, const std::vector<double>& rewards) {
    if (!due(episode) || episode <= last_episode_)
      throw PipelineError("ValidationSelector: episode " + std::to_string(episode) + " is not the next validation after episode " +
                          std::to_string(last_episode_) + " (every " + std::to_string(every_) + " after " + std::to_string(explore_episodes_) + ")");
    if (rewards.empty()) throw PipelineError("ValidationSelector: episode " + std::to_string(episode) + " has no validation rewards");
    double mean = 0;
    for (const double r : rewards) {
      if (!std::isfinite(r)) throw PipelineError("ValidationSelector: episode " + std::to_string(episode) + " has a non-finite validation reward");
      mean += r;
    }
    mean /= static_cast<double>(rewards.size());
    if (!first_rewards_.empty() && rewards.size() != first_rewards_.size())
      throw PipelineError("ValidationSelector: episode " + std::to_string(episode) + " has " + std::to_string(rewards.size()) +
                          " validation rewards, the first validation " + std::to_string(first_rewards_.size()));
    last_episode_ = episode;
    if (best_episode_ == 0) {
      first_rewards_ = rewards;
    } else {
      if (!(mean > best_mean_)) return false;
      if (rule_ == ValidationRule::significant_gain) {
        if (rewards.size() < 2)
          throw PipelineError("ValidationSelector: the significant_gain rule needs at least 2 validation starts, episode " + std::to_string(episode) + " has 1");
        if (!paired_t_test_greater(rewards, first_rewards_, k_validation_confidence).significant) return false;
      }
    }
    best_mean_ = mean;
    best_episode_ = episode;
    return true;
  }

  /// The episode whose policy is the best so far (0: none validated yet) and its mean reward.
  [[nodiscard]] int best_episode() const { return best_episode_; }
  [[nodiscard]] double best_mean() const { return best_mean_; }
  [[nodiscard]] int every() const { return every_; }
  [[nodiscard]] ValidationRule rule() const { return rule_; }

 private:
  int explore_episodes_;
  int every_;
  ValidationRule rule_;
  int last_episode_ = 0;
  int best_episode_ = 0;
  double best_mean_ = 0.0;
  std::vector<double> first_rewards_;
};

}  // namespace hudor::pipeline
