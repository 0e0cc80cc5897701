"""imrl from Python: world plugins with Gymnasium's API, manifests run and run directories read
as pandas DataFrames. Signals written in Python run inside the host through imrl/python-v1 (see
docs/python.md)."""

from ._imrl import Error
from ._registry import describe, plugins
from ._runs import Run, RunError, open, run
from ._world import World, make

__all__ = ["Error", "Run", "RunError", "World", "describe", "make", "open", "plugins", "run"]
