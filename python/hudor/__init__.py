"""hudor from Python: the C++ library's robot models, IK, retargeting, tracking and rewards.

    import hudor
    q = hudor.kinematics.JacoAllegro.mid_limits()
    tips = hudor.kinematics.JacoAllegro.tip_positions(q)        # (4, 3), m, arm base frame

Modules: kinematics (the generated robot models, their IK solvers and retargeting), ik, retarget,
collision, tracking, reward. Every error the C++ library raises arrives as hudor.Error (a
ValueError) or one of its subclasses, with the C++ message. docs/python.md shows every call.
"""
from ._hudor import Error, FileError, RetargetError, CollisionError, TrackingError, RewardError
from . import collision, ik, kinematics, retarget, reward, tracking

__all__ = ["Error", "FileError", "RetargetError", "CollisionError", "TrackingError", "RewardError",
           "collision", "ik", "kinematics", "retarget", "reward", "tracking"]
