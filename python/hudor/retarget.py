"""Demonstration folders, calibration, alignment of the fingertips to the camera frames (retargeting itself is a model's: JacoAllegro.retarget_demonstration)."""
from . import _hudor
from ._native import reexport

__all__ = reexport(globals(), _hudor.retarget)
