#pragma once
// The policy stage (one include for all of it): DrQ-v2 residual-policy learning on Eigen (see docs/perf/policy.md).
//   network.hpp          Linear / ReLU / Tanh / LayerNorm, Mlp, Adam, orthogonal init
//   replay_buffer.hpp    ring replay with n-step returns, running observation statistics
//   schedule.hpp         std schedules "0.1" / "linear(a, b, steps)"
//   exploration.hpp      OU and scheduled OU noise, exploration masks, the paper's task presets
//   drqv2.hpp            the DrqV2 learner and DrqV2Config
//   residual_policy.hpp  a = a_r + mask * residual_limit * pi(obs)
//   checkpoint.hpp       versioned, checksummed, atomic checkpoint files
//   rng.hpp              the serialisable RNG

#include "hudor/policy/residual_policy.hpp"
