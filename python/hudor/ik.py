"""What every model's IK solvers share: IkResult, RestartOptions, TableClearanceOptions (the solvers are classes of each model: JacoAllegro.DampedLeastSquaresIk, ...)."""
from . import _hudor
from ._native import reexport

__all__ = reexport(globals(), _hudor.ik)
