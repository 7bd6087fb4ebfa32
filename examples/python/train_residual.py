#!/usr/bin/env python3
"""A residual policy trained with PyTorch in hudor's simulated paper sliding, with the HuDOR reward.

    PYTHONPATH=build/python /usr/bin/python3 examples/python/train_residual.py --demo DIR [--episodes N]
        [--seed S] [--evaluate K] [--starts dev|test] [--csv FILE]

DIR: a demonstration folder (hudor-make-demo --task paper_sliding --out DIR makes one). Each episode
replays the demonstration's fingertip targets from the next of run S's train starts (hudor.TaskEnv:
the starts hudor-train --seed S draws) while a small
network, observation -> Gaussian residual squashed into the task's action space, picks the residual
of every step; after the episode, the HuDOR reward of each step (info["rewards"]: the object's tracked
motion against the human's) trains it by REINFORCE with a running baseline. One progress line per
episode (reward, the task's measure, time, ETA), a CSV log with --csv, and with --evaluate K the
policy's mean action on K of hudor-eval's starts (hudor.evaluate; the dev starts, where choices are
made, unless --starts test), printed as hudor-eval's row.

A sketch of what a researcher's own learner plugs into, not hudor's DrQ-v2 (hudor-train): a few
episodes show it running, they do not make it good.
"""
import argparse
import csv
import sys
import time

import hudor  # before torch: its OpenGL (OSMesa, MuJoCo's offscreen rendering) must be the one loaded first
import torch


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--demo", required=True, help="a demonstration folder (paper sliding)")
    parser.add_argument("--episodes", type=int, default=20)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--lr", type=float, default=3e-3)
    parser.add_argument("--std", type=float, default=0.5, help="exploration: the Gaussian's std before squashing")
    parser.add_argument("--evaluate", type=int, default=0, help="then evaluate the mean action on this many of hudor-eval's starts")
    parser.add_argument("--starts", choices=["dev", "test"], default="dev", help="the start set of --evaluate (test: for a table only)")
    parser.add_argument("--csv", help="one row per episode")
    args = parser.parse_args()
    if args.episodes < 1:
        parser.error("--episodes must be at least 1")
    torch.manual_seed(args.seed)
    torch.set_num_threads(1)

    env = hudor.TaskEnv(args.demo)
    bound = torch.tensor(env.action_space.high, dtype=torch.float32)  # 0 on the axes the task does not explore
    n_obs, n_act = env.observation_space.shape[0], env.action_space.shape[0]
    net = torch.nn.Sequential(torch.nn.Linear(n_obs, 64), torch.nn.Tanh(), torch.nn.Linear(64, 64), torch.nn.Tanh(),
                              torch.nn.Linear(64, n_act))
    optimiser = torch.optim.Adam(net.parameters(), lr=args.lr)
    print(f"{env.task}: {env.max_episode_steps} steps an episode, residual up to {float(bound.max()) * 1e3:.0f} mm "
          f"on {int((bound > 0).sum())} of {n_act} axes; torch {torch.__version__}", flush=True)

    log = None
    if args.csv:
        log = open(args.csv, "w", newline="")
        writer = csv.writer(log)
        writer.writerow(["episode", "reward", "measure", "success", "seconds"])
    baseline = None
    start = time.monotonic()
    for episode in range(args.episodes):
        t0 = time.monotonic()
        obs, _ = env.reset(seed=args.seed if episode == 0 else None)  # run S's train starts 1, 2, ..
        log_probs, done = [], False
        while not done:
            mean = net(torch.as_tensor(obs))
            dist = torch.distributions.Normal(mean, args.std)
            u = dist.sample()
            log_probs.append(dist.log_prob(u).sum())
            action = (torch.tanh(u) * bound).double().numpy()  # inside the action space by construction
            obs, reward, terminated, truncated, info = env.step(action)
            done = terminated or truncated
        rewards = torch.as_tensor(info["rewards"], dtype=torch.float32)
        returns = torch.flip(torch.cumsum(torch.flip(rewards, [0]), 0), [0])  # reward to go of each step
        baseline = returns.detach().mean() if baseline is None else 0.8 * baseline + 0.2 * returns.detach().mean()
        advantage = returns - baseline
        advantage = advantage / (advantage.std() + 1e-8)
        loss = -(torch.stack(log_probs) * advantage).sum()
        optimiser.zero_grad()
        loss.backward()
        optimiser.step()
        seconds = time.monotonic() - t0
        eta = (time.monotonic() - start) / (episode + 1) * (args.episodes - episode - 1)
        print(f"episode {episode + 1}/{args.episodes}  reward {reward:.4f}  {info['measure']:.2f} {env.session.success_unit}  "
              f"{'success' if info['success'] else 'failure'}  {seconds:.1f} s  ETA {eta:.0f} s", flush=True)
        if log:
            writer.writerow([episode + 1, reward, info["measure"], int(info["success"]), f"{seconds:.3f}"])
            log.flush()
    if log:
        log.close()

    if args.evaluate > 0:
        def mean_action(observation):
            with torch.no_grad():
                return (torch.tanh(net(torch.as_tensor(observation))) * bound).double().numpy()

        row = hudor.evaluate(mean_action, env, starts=args.starts, configs=args.evaluate, method="torch_reinforce")[0]
        print(f"evaluation on {row['evaluations']} of hudor-eval's {row['start_set']} starts: {row['successes']} successes, "
              f"{row['measure_mean']:.2f} +- {row['measure_std']:.2f} {row['measure_unit']}", flush=True)
    env.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())
