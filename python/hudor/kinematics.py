"""The generated robot models (JacoAllegro, AllegroHandRight, KinovaJ2n6s300, KinovaJ2n6s300Gripper): kinematics, limits, IK solvers, retargeting."""
from . import _hudor
from ._native import reexport

__all__ = reexport(globals(), _hudor.kinematics)
