"""hudor from Python: the C++ library's robot models, IK, retargeting, tracking and rewards.

    import hudor
    q = hudor.kinematics.JacoAllegro.mid_limits()
    tips = hudor.kinematics.JacoAllegro.tip_positions(q)        # (4, 3), m, arm base frame

Modules: kinematics (the generated robot models, their IK solvers and retargeting), ik, retarget,
collision, tracking, reward, env (the task session as a gymnasium-style environment: TaskEnv, and
evaluate, hudor-eval's protocol with a Python policy). Every error the C++ library raises arrives as hudor.Error (a
ValueError) or one of its subclasses, with the C++ message. docs/python.md shows every call.
"""
from ._hudor import Error, FileError, RetargetError, CollisionError, TrackingError, RewardError
from . import collision, env, ik, kinematics, retarget, reward, tracking
from .env import TaskEnv, evaluate

__all__ = ["Error", "FileError", "RetargetError", "CollisionError", "TrackingError", "RewardError",
           "collision", "env", "ik", "kinematics", "retarget", "reward", "tracking", "TaskEnv", "evaluate"]
for _name in ("ExperimentError", "PipelineError", "PolicyError", "EnvError", "SimError"):  # with the simulator
    if hasattr(_hudor, _name):
        globals()[_name] = getattr(_hudor, _name)
        __all__.append(_name)
