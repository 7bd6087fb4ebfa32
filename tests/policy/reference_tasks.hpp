#pragma once
// The reference code's four task configurations for the JACO + Allegro (configs/task/*: the
// exploration mask over [index, middle, ring, thumb] x [x, y, z] and the residual limit), as test
// inputs for the policy's four-tip instantiation. The tasks the apps run are tasks/*.json, some
// of which deviate from these (each file says why).

#include <array>
#include <string_view>

#include "hudor/policy/residual_policy.hpp"

namespace hudor::test {

struct TaskPreset {
  std::string_view name;
  policy::ExplorationMask<4> exploration_mask;
  double residual_limit_m;
};

// clang-format off
/// Bread picking: x of all fingers, +-5 cm.
inline constexpr TaskPreset k_bread_picking{"bread_picking",
    {true, false, false, true, false, false, true, false, false, true, false, false}, 0.05};
/// Card sliding: thumb x and y, +-1 cm.
inline constexpr TaskPreset k_card_sliding{"card_sliding",
    {false, false, false, false, false, false, false, false, false, true, true, false}, 0.01};
/// Music box: index and thumb xyz, +-7 mm.
inline constexpr TaskPreset k_music_box{"music_box",
    {true, true, true, false, false, false, false, false, false, true, true, true}, 0.007};
/// Paper sliding: x and z of all fingers, +-1.5 cm.
inline constexpr TaskPreset k_paper_sliding{"paper_sliding",
    {true, false, true, true, false, true, true, false, true, true, false, true}, 0.015};
// clang-format on
inline constexpr std::array<TaskPreset, 4> k_task_presets{k_bread_picking, k_card_sliding, k_music_box, k_paper_sliding};

/// A four-tip residual policy's configuration for one of them.
[[nodiscard]] inline policy::ResidualPolicyConfig<4> config_for(const TaskPreset& task) {
  policy::ResidualPolicyConfig<4> c;
  c.exploration_mask = task.exploration_mask;
  c.residual_limit_m = task.residual_limit_m;
  return c;
}

}  // namespace hudor::test
