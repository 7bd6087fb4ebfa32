"""The task session (the one hudor-train and hudor-eval run in) as an environment with gymnasium's API,
without importing gymnasium (Debian has none):

    env = hudor.env.TaskEnv("runs/demo/paper_sliding/demo")       # the demonstration folder
    obs, info = env.reset(seed=3)
    obs, reward, terminated, truncated, info = env.step(residual)  # until terminated or truncated
    env.render(); env.close()

An episode replays the demonstration's fingertip targets a_r (one step per control period, 5 Hz):
an action is the residual added to them at one step, in metres, robot base frame, three axes per
fingertip (index, middle, ring, thumb), within the task's residual limit on the axes its exploration
mask explores and 0 on the others (action_space). Every command passes the session's safety layer
(joint and velocity limits, workspace, watchdog). An action outside the space, of the wrong shape
or with a NaN is refused with a ValueError, never clamped. The observation is the residual policy's, the paper's
(observation_space): the replayed fingertip targets a_r^t with the object's offset (12), the
measured fingertips' change over the last command s^t - s^(t-1) (12; 0 before the first), the
object's centroid (2, image fractions) and its tracked motion since frame 0 (3).

The starts come from hudor's three disjoint sets (experiment/start_sets.hpp): reset(seed=S) starts
episode 1 of a run with seed S on the train starts, each reset() after it the next episode, as
hudor-train draws them (train_start); options={"start_set": "dev" | "test", "index": i} starts from
dev start i (for every choice) or test start i (for the tables only).

The reward is the paper's: computed when the episode ends, from the object's tracks through the
whole rollout against the human video (the session's reward: hudor, point_ot or image_ot, raw, not
auto-scaled; hudor.reward.EpisodeRewardScaler scales as the reference does). Every step but the last
returns 0; the last returns the episode's total, and its info["rewards"] the reward of each step
(step t gets frame t's), which is how hudor-train assigns them. The episode ends after the
demonstration's length: terminated, as hudor-train ends its episodes by default (nothing follows
the replayed demonstration), or truncated (a time limit) for a task whose file says
training.episode_end = "bootstrap", the reference's.

hudor.env.evaluate(policy, task, starts="test") plays hudor-eval's protocol with any callable policy
(observation -> residual) on the test starts (or, starts="dev", the dev starts) and returns its
rows, the same as hudor-eval's JSON rows.
"""
import os
import pathlib

import numpy as np

from . import _hudor

_native = getattr(_hudor, "env", None)
DATA = pathlib.Path(__file__).resolve().parent / "data"


class Box:
    """A box of numpy values, as gymnasium.spaces.Box describes one: shape, dtype, low and high."""

    def __init__(self, low, high, dtype=np.float64):
        self.dtype = np.dtype(dtype)
        self.low = np.asarray(low, dtype=self.dtype)
        self.high = np.asarray(high, dtype=self.dtype)
        if self.low.shape != self.high.shape:
            raise ValueError(f"Box: low {self.low.shape} and high {self.high.shape} differ in shape")
        self.shape = self.low.shape
        for a in (self.low, self.high):
            a.setflags(write=False)

    def contains(self, x):
        x = np.asarray(x)
        return x.shape == self.shape and bool(np.all(np.isfinite(x))) and bool(np.all((x >= self.low) & (x <= self.high)))

    def sample(self, rng=None):
        """A point drawn uniformly in the box (an unbounded axis: normal)."""
        rng = rng if rng is not None else np.random.default_rng()
        finite = np.isfinite(self.low) & np.isfinite(self.high)
        out = np.where(finite, rng.uniform(np.where(finite, self.low, 0), np.where(finite, self.high, 0)), rng.standard_normal(self.shape))
        return out.astype(self.dtype)

    def __repr__(self):
        return f"Box(shape={self.shape}, dtype={self.dtype}, low={self.low.min()}..{self.low.max()}, high={self.high.min()}..{self.high.max()})"


def _require_sim():
    if _native is None:
        raise _hudor.Error("hudor.env needs the simulator: this hudor was built without MuJoCo")


# The start sets an environment resets to by name (experiment/start_sets.hpp): start i of the dev set
# (every choice: hudor-eval --starts dev, hudor-train's validation) or of the test set (the tables only).
START_SETS = {"dev": _native.dev_start, "test": _native.test_start} if _native is not None else {}


class TaskEnv:
    """A task's session in simulation as an environment with gymnasium's API (see the module's text).

    demo: the demonstration folder; task: its task (default: the one the demonstration names);
    reward: hudor | point_ot | image_ot; offset: apply the detected object's offset (the spatial
    generalisation, as hudor-eval); area_scale: the start area scaled about its centre;
    environment: "sim" (the task's MuJoCo scene). tasks_dir and robot_urdf default to the copies
    packaged with hudor (tasks/, robots/jaco_allegro.urdf)."""

    metadata = {"render_modes": ["rgb_array"]}

    def __init__(self, demo, task="", reward="hudor", offset=True, area_scale=1.0, grid_size=None, tasks_dir=None, robot_urdf=None,
                 environment="sim", render_mode=None):
        if environment != "sim":
            raise ValueError(f"TaskEnv: environment '{environment}': this hudor has the simulated environment ('sim') only")
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"TaskEnv: render_mode '{render_mode}', expected None or 'rgb_array'")
        _require_sim()
        grid = {} if grid_size is None else {"grid_size": grid_size}  # None: the library's default (tracking::k_default_grid_size)
        self._session = _native.SimSession(os.fspath(demo), os.fspath(tasks_dir or DATA / "tasks"), os.fspath(robot_urdf or DATA / "jaco_allegro.urdf"),
                                           task=task, start_seed=0, reward=reward, **grid)
        self.render_mode = render_mode
        self.offset = bool(offset)
        self.area_scale = float(area_scale)
        self.task = self._session.task
        self.metadata = dict(TaskEnv.metadata, render_fps=self._session.control_rate_hz)
        bound = self._session.residual_limit_m * self._session.exploration_mask
        self.action_space = Box(-bound, bound, np.float64)
        n = self._session.observation_size
        self.observation_space = Box(np.full(n, -np.inf), np.full(n, np.inf), np.float32)
        self.max_episode_steps = self._session.steps - 1
        self._run_seed = None  # the train starts' run seed (reset(seed=)), and its last episode
        self._episode = 0
        self._terminal_end = self._session.terminal_episode_end
        self._closed = False

    @property
    def session(self):
        """The compiled session (hudor._hudor.env.SimSession)."""
        return self._session

    def reset(self, seed=None, options=None):
        """Starts an episode: (observation, info). seed: a run's seed S: the episode is the first of
        run S on the train starts (its objects drawn over the task's area, reproducibly; the same
        seed and actions give the same episode); without one, the run's next episode (a run seed
        drawn from the system's entropy when none was given yet), as hudor-train draws its
        episodes. options: {"start": "demo"} starts from the demonstration's objects;
        {"start_set": "dev" | "test", "index": i} from dev start i (for every choice) or test start
        i (for the tables only); {"offset": bool} overrides the environment's;
        {"base_correction_m": (x, y, z)} adds a run's base correction below every step's residual
        (a CheckpointPolicy's base_correction_m, hudor-train --base-correction). info names the
        start: start_set, start_index, seed (the seed its objects are drawn from)."""
        self._check_open()
        options = dict(options or {})
        unknown = set(options) - {"start", "start_set", "index", "offset", "base_correction_m"}
        if unknown:
            raise ValueError(f"reset: unknown options {sorted(unknown)} (start, start_set, index, offset, base_correction_m)")
        base = options.get("base_correction_m")
        if base is not None:
            base = [float(v) for v in base]
        offset = bool(options.get("offset", self.offset))
        if seed is not None and int(seed) < 0:
            raise ValueError(f"reset: seed {seed} must not be negative")
        if options.get("start") == "demo":
            start = None
        elif "start_set" in options:
            name = options["start_set"]
            if name not in START_SETS:
                raise ValueError(f"reset: start_set '{name}', expected one of {sorted(START_SETS)} (the train starts: reset(seed=))")
            index = int(options.get("index", 0))
            if index < 0:
                raise ValueError(f"reset: index {index} must not be negative")
            start = START_SETS[name](index)
        elif "start" in options:
            raise ValueError(f"reset: start '{options['start']}', expected 'demo'")
        else:
            if seed is not None:
                self._run_seed, self._episode = int(seed), 0
            elif self._run_seed is None:
                self._run_seed, self._episode = int(np.random.SeedSequence().entropy % 2**63), 0
            self._episode += 1
            start = _native.train_start(self._run_seed, self._episode)
        obs = self._session.begin(start, self.area_scale, offset, base)
        info = {"start_set": start.set if start else "demo", "start_index": start.index if start else None,
                "seed": start.seed if start else None, "step": 0, "offset": offset}
        if start is not None and start.set == "train":
            info["run_seed"] = self._run_seed
        return obs, info

    def step(self, action):
        """Commands the residual for the next step: (observation, reward, terminated, truncated, info)."""
        self._check_open()
        if not self._session.in_episode:
            raise ValueError("step: no episode in progress (call reset first)")
        action = np.asarray(action, dtype=np.float64)
        if action.shape != self.action_space.shape:
            raise ValueError(f"step: action shape {action.shape}, expected {self.action_space.shape}")
        obs, done = self._session.step(action)  # checked against the bounds there: refused, never clamped
        info = {"step": self._session.next_step - 1 if not done else self.max_episode_steps}
        if not done:
            return obs, 0.0, False, False, info
        result = self._session.finish()
        rewards = result["rewards"][1:]  # frame t's reward belongs to step t
        info.update(result, rewards=rewards, frame_rewards=result["rewards"])
        return obs, float(rewards.sum()), self._terminal_end, not self._terminal_end, info

    def render(self):
        """The camera's latest frame (H, W, 3) uint8 RGB (render_mode 'rgb_array'), else None."""
        self._check_open()
        return self._session.frame() if self.render_mode == "rgb_array" else None

    def close(self):
        if not self._closed:
            self._session.close()
            self._closed = True

    def checkpoint_policy(self, runs, method="hudor", checkpoint="best"):
        """The policy a hudor-train run left in runs/<method>/ (checked against this session: task,
        demonstration, reward), as a callable observation -> residual (its actor's mean action)."""
        self._check_open()
        return self._session.checkpoint_policy(os.fspath(runs), method, checkpoint)

    def _check_open(self):
        if self._closed:
            raise ValueError("TaskEnv: closed")

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def evaluate(policy, task, starts="test", configs=30, method="python", area_scale=1.0, offset=True):
    """hudor-eval's protocol with a Python policy: starts 0 .. configs-1 of the set named starts
    ("test", hudor-eval's default: for the tables only; "dev": for every choice), each played once
    with residual = policy(observation) at each step (None: the open-loop replay), judged by the
    task; returns its rows (one: the method's), as hudor-eval's JSON rows (start_set,
    successes_ci95, demo_seed, training_seed, ...). task: a TaskEnv, or a demonstration folder (a
    TaskEnv is made for it). A policy with begin_episode() is told of each episode's start; its
    episodes_trained, training_seed and checkpoint attributes, when it has them, go into the row."""
    import json

    if starts not in ("test", "dev"):
        raise ValueError(f"evaluate: starts '{starts}', expected 'test' (hudor-eval's default) or 'dev'")
    env = task if isinstance(task, TaskEnv) else TaskEnv(task, area_scale=area_scale, offset=offset)
    try:
        row = env.session.evaluate(policy, "replay" if policy is None else method, starts, int(configs), float(area_scale), bool(offset))
    finally:
        if env is not task:
            env.close()
    return [json.loads(row)]
