"""hudor.env: the task session as a gymnasium-style environment, against its API contract (types,
shapes, bounds, seeding gives the same episode, terminated / truncated, bad actions refused), the
replay against hudor-replay, hudor.evaluate against hudor-eval for the same checkpoint, and the
example that trains a residual policy with PyTorch."""
import fcntl
import json
import os
import pathlib
import shutil
import subprocess
import sys

import numpy as np
import pytest

import hudor
from conftest import SOURCE_DIR, app, run

if not hasattr(hudor._hudor, "env"):
    pytest.skip("HUDOR_SKIPPED: hudor was built without the simulator", allow_module_level=True)

SCRATCH = pathlib.Path(os.environ.get("HUDOR_BINARY_DIR", SOURCE_DIR / "build")) / "test_scratch" / "python_env"


def shared(name, make, inputs):
    """SCRATCH/name, made once by make(path) for every test process (a lock serialises them), and
    made again when one of inputs (the apps that make it, what they read) is newer than it."""
    SCRATCH.mkdir(parents=True, exist_ok=True)
    path, done = SCRATCH / name, SCRATCH / f"{name}.done"
    with open(SCRATCH / f"{name}.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        if not done.exists() or any(os.path.getmtime(i) > done.stat().st_mtime for i in inputs):
            done.unlink(missing_ok=True)
            shutil.rmtree(path, ignore_errors=True)
            make(path)
            done.write_text("")
    return path


def demo():
    """A simulated paper-sliding demonstration (hudor-make-demo, seed 0)."""
    exe = app("hudor-make-demo")
    return shared("demo", lambda p: run(exe, "--task", "paper_sliding", "--seed", "0", "--out", p, "--force"), [exe])


def trained_runs():
    """RUNS/hudor: a 2-episode hudor-train run on demo() (the first episode exploring)."""
    exe, d = app("hudor-train"), demo()
    return shared("runs", lambda p: run(exe, "--demo", d, "--out", p / "hudor", "--episodes", "2", "--explore-episodes", "1", "--seed", "3",
                                        "--quiet"), [exe, SCRATCH / "demo.done"])


@pytest.fixture(scope="module")
def env():
    e = hudor.TaskEnv(demo(), render_mode="rgb_array")
    yield e
    e.close()


def test_spaces_types_and_shapes(env):
    assert env.task == "paper_sliding"
    assert env.observation_space.shape == (29,) and env.observation_space.dtype == np.float32
    limit = 0.015  # tasks/paper_sliding.json: x and z of every fingertip explored, 15 mm
    np.testing.assert_array_equal(env.action_space.high, limit * np.tile([1.0, 0.0, 1.0], 4))
    np.testing.assert_array_equal(env.action_space.low, -env.action_space.high)
    obs, info = env.reset(seed=1)
    assert isinstance(obs, np.ndarray) and obs.dtype == np.float32 and obs.shape == (29,)
    assert env.observation_space.contains(obs) and isinstance(info, dict)
    # Run 1's first episode on the train starts, hudor-train's start (seeds with the top bit set: no dev or test start).
    native = hudor._hudor.env
    assert info["start_set"] == "train" and info["run_seed"] == 1 and info["start_index"] == 1
    assert info["seed"] == native.train_start(1, 1).seed and info["seed"] >= 2**63
    # The paper's observation: the replayed targets a_r^1 (+ offset), then s^0 - s^(-1) = 0 before the first command.
    np.testing.assert_array_equal(obs[12:24], 0.0)
    assert np.all(np.abs(obs[:12]) < 2.0) and np.any(obs[:12] != 0)
    obs, reward, terminated, truncated, info = env.step(np.zeros(12))
    assert obs.shape == (29,) and isinstance(reward, float) and terminated is False and truncated is False
    assert info["step"] == 1
    frame = env.render()
    assert frame.dtype == np.uint8 and frame.ndim == 3 and frame.shape[2] == 3
    assert env.action_space.contains(env.action_space.sample(np.random.default_rng(0)))


def play(env, seed, actions):
    obs, _ = env.reset(seed=seed)
    observations, rewards = [obs], []
    for a in actions:
        obs, reward, terminated, truncated, info = env.step(a)
        observations.append(obs)
        rewards.append(reward)
        if terminated or truncated:
            return np.array(observations), np.array(rewards), info, terminated, truncated
    pytest.fail("the episode did not end")


def test_seeding_gives_the_same_episode_and_the_end_is_a_time_limit(env):
    rng = np.random.default_rng(4)
    actions = [env.action_space.sample(rng) for _ in range(env.max_episode_steps)]
    first = play(env, 7, actions)
    second = play(env, 7, actions)
    np.testing.assert_array_equal(first[0], second[0])
    np.testing.assert_array_equal(first[1], second[1])
    obs, rewards, info, terminated, truncated = first
    assert len(rewards) == env.max_episode_steps and terminated and not truncated  # hudor-train's default: a terminal end
    np.testing.assert_array_equal(rewards[:-1], 0.0)
    assert rewards[-1] == pytest.approx(info["rewards"].sum()) and len(info["rewards"]) == env.max_episode_steps
    assert np.all(info["rewards"] <= 0) and isinstance(info["success"], bool) and info["refusals"] == []
    other = play(env, 8, actions)
    assert not np.array_equal(other[0][0], first[0][0])  # another start
    with pytest.raises(ValueError, match="no episode in progress"):
        env.step(np.zeros(12))
    # After the step, the observation's change is the measured fingertips' over the command.
    assert np.any(first[0][1][12:24] != 0)
    # reset() without a seed: the run's next episode, as hudor-train draws them.
    native = hudor._hudor.env
    _, info = env.reset()
    assert info["run_seed"] == 8 and info["start_index"] == 2 and info["seed"] == native.train_start(8, 2).seed
    # The named sets: dev start i at seed 1000000 + i, test start i at 5000000 + i (experiment/start_sets.hpp).
    _, info = env.reset(options={"start_set": "dev", "index": 3})
    assert (info["start_set"], info["start_index"], info["seed"]) == ("dev", 3, 1000003) and "run_seed" not in info
    _, info = env.reset(options={"start_set": "test", "index": 0})
    assert (info["start_set"], info["seed"]) == ("test", 5000000)
    with pytest.raises(ValueError, match="start_set 'train'"):
        env.reset(options={"start_set": "train"})
    with pytest.raises(hudor.Error, match="dev start 1000: each set has starts 0..999"):
        env.reset(options={"start_set": "dev", "index": 1000})


def test_bad_actions_are_refused_not_clamped(env):
    env.reset(seed=2)
    bad = np.zeros(12)
    bad[0] = 0.02
    with pytest.raises(ValueError, match=r"entry 0 \(.*x\) is 0.02.* outside the task's residual bounds .* refused, not clamped"):
        env.step(bad)
    bad = np.zeros(12)
    bad[1] = 0.001
    with pytest.raises(ValueError, match="an axis the task does not explore"):
        env.step(bad)
    with pytest.raises(ValueError, match="shape"):
        env.step(np.zeros(11))
    nan = np.zeros(12)
    nan[5] = np.nan
    with pytest.raises(ValueError, match="is nan"):
        env.step(nan)
    assert env.step(np.zeros(12))[4]["step"] == 1  # nothing refused was commanded
    with pytest.raises(ValueError, match="unknown options"):
        env.reset(options={"seeds": 1})


def test_the_zero_residual_from_the_demonstrations_start_is_hudor_replays_replay(env):
    replay = json.loads(run(app("hudor-replay"), "--demo", demo(), "--json").stdout)
    obs, info = env.reset(options={"start": "demo", "offset": False})
    done = False
    while not done:
        obs, reward, terminated, truncated, info = env.step(np.zeros(12))
        done = terminated or truncated
    assert info["measure"] == pytest.approx(replay["measure"], abs=1e-9)
    assert info["success"] == replay["success"]


def test_evaluate_gives_hudor_evals_rows_for_the_replay_and_any_callable(env):
    out = run(app("hudor-eval"), "--demo", demo(), "--methods", "replay", "--configs", "2", "--json")
    expected = [json.loads(line) for line in out.stdout.splitlines()]
    assert expected[0]["start_set"] == "test" and expected[0]["demo_seed"] == 0 and len(expected[0]["successes_ci95"]) == 2
    assert hudor.evaluate(None, env, configs=2) == expected
    dev = run(app("hudor-eval"), "--demo", demo(), "--methods", "replay", "--starts", "dev", "--configs", "2", "--json")
    expected_dev = [json.loads(line) for line in dev.stdout.splitlines()]
    assert expected_dev[0]["start_set"] == "dev" and hudor.evaluate(None, env, starts="dev", configs=2) == expected_dev
    # Any callable: a policy that always returns the zero residual plays the replay's episodes, scored as a method of its own.
    zero = hudor.evaluate(lambda obs: np.zeros(12), env, configs=2, method="zero")[0]
    assert zero["method"] == "zero" and zero["measure_mean"] == pytest.approx(expected[0]["measure_mean"], abs=1e-9)
    assert {k: v for k, v in zero.items() if k != "method"} == {k: v for k, v in expected[0].items() if k != "method"}
    with pytest.raises(ValueError, match="outside the task's residual bounds"):
        hudor.evaluate(lambda obs: np.full(12, 1.0), env, configs=1)
    with pytest.raises(ValueError, match="starts 'train'"):
        hudor.evaluate(None, env, starts="train")


def test_evaluate_gives_hudor_evals_rows_for_the_same_checkpoint(env):
    runs = trained_runs()
    out = run(app("hudor-eval"), "--demo", demo(), "--runs", runs, "--methods", "hudor", "--configs", "2", "--json")
    expected = [json.loads(line) for line in out.stdout.splitlines()]
    policy = env.checkpoint_policy(runs, "hudor")
    assert policy.episodes_trained == 2 and policy.checkpoint == "best" and policy.training_seed == 3
    assert expected[0]["training_seed"] == 3 and expected[0]["checkpoint"] == "best" and expected[0]["start_set"] == "test"
    assert hudor.evaluate(policy, env, configs=2, method="hudor") == expected


def based_runs():
    """RUNS/hudor around a constant: hudor-gap's 3-level grid on dev start 0 (RUNS/constant/gap.json),
    then a 2-episode hudor-train --base-correction run on demo()."""
    gap, train, d = app("hudor-gap"), app("hudor-train"), demo()

    def make(p):
        (p / "constant").mkdir(parents=True)
        run(gap, "--demo", d, "--levels", "3", "--starts", "1", "--out", p / "constant" / "gap.json")
        run(train, "--demo", d, "--out", p / "hudor", "--episodes", "2", "--explore-episodes", "1", "--seed", "3", "--quiet",
            "--base-correction", p / "constant" / "gap.json")
    return shared("based_runs", make, [gap, train, SCRATCH / "demo.done"])


def test_evaluate_plays_a_runs_base_correction_as_hudor_eval_does(env):
    runs = based_runs()
    grid = json.loads((runs / "constant" / "gap.json").read_text())
    out = run(app("hudor-eval"), "--demo", demo(), "--runs", runs, "--methods", "hudor", "--configs", "2", "--json")
    expected = [json.loads(line) for line in out.stdout.splitlines()]
    policy = env.checkpoint_policy(runs, "hudor")
    assert list(policy.base_correction_m) == grid["best_reward"]["correction_m"]
    assert any(v != 0 for v in policy.base_correction_m)  # paper's replay needs one (tests/apps/test_gap.cpp)
    assert expected[0]["correction_m"] == grid["best_reward"]["correction_m"] and expected[0]["grid_episodes"] == 9
    assert hudor.evaluate(policy, env, configs=2, method="hudor") == expected
    # Stepping by hand: the base given to reset, the policy's residual each step, the same episode as evaluate's first.
    obs, _ = env.reset(options={"start_set": "test", "index": 0, "base_correction_m": policy.base_correction_m})
    policy.begin_episode()
    done = False
    while not done:
        obs, _, terminated, truncated, info = env.step(policy(obs))
        done = terminated or truncated
    first = hudor.evaluate(policy, env, configs=1, method="hudor")[0]
    assert info["measure"] == pytest.approx(first["measure_mean"], abs=1e-9)
    # Without the base the same policy plays another episode (the base moves the fingertips).
    obs, _ = env.reset(options={"start_set": "test", "index": 0})
    policy.begin_episode()
    done = False
    while not done:
        obs, _, terminated, truncated, bare = env.step(policy(obs))
        done = terminated or truncated
    assert bare["measure"] != pytest.approx(info["measure"], abs=1e-6)
    with pytest.raises(ValueError, match="base_correction_m"):
        env.reset(options={"base_correction_m": (0.0, float("nan"), 0.0)})
    with pytest.raises(ValueError, match="base_correction_m"):
        env.reset(options={"base_correction_m": (0.0, 0.0)})


def test_the_pytorch_example_trains_and_prints_progress(tmp_path):
    pytest.importorskip("torch")
    example = SOURCE_DIR / "examples" / "python" / "train_residual.py"
    p = subprocess.run([sys.executable, str(example), "--demo", str(demo()), "--episodes", "3", "--seed", "0"], capture_output=True, text=True,
                       timeout=600)
    assert p.returncode == 0, p.stdout + p.stderr
    lines = [l for l in p.stdout.splitlines() if l.startswith("episode ")]
    assert len(lines) == 3 and "reward" in lines[0] and "ETA" in lines[0]
