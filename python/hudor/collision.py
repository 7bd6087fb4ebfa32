"""The table the hand keeps off (Table.halfspace, Table.box, in_frame)."""
from . import _hudor
from ._native import reexport

__all__ = reexport(globals(), _hudor.collision)
