"""Point tracks (.npy, CoTracker layouts), masks from an HSV range or a PNG, query points, the rigid-object tracker over numpy frames."""
from . import _hudor
from ._native import reexport

__all__ = reexport(globals(), _hudor.tracking)
