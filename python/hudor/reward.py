"""Object motion, HuDOR's object-oriented reward (dense or the last k frames), the episode scale, Sinkhorn, Point-OT and Image-OT."""
from . import _hudor
from ._native import reexport

__all__ = reexport(globals(), _hudor.reward)
