"""matplotlib for the figure modules, imported only when a figure is drawn (the `plot` extra)."""

from __future__ import annotations

import os
import sys

from .errors import ParameterError


def pyplot():
    """matplotlib.pyplot, with the Agg backend unless the user chose one.

    A backend the user chose (a notebook's inline one, MPLBACKEND) is kept.
    """
    try:
        import matplotlib

        if "matplotlib.pyplot" not in sys.modules and not os.environ.get("MPLBACKEND"):
            matplotlib.use("Agg", force=False)
        import matplotlib.pyplot as plt
    except ImportError as exc:  # pragma: no cover - depends on the extra
        raise ParameterError("plots need matplotlib: pip install 'spinmodel[plot]'") from exc
    return plt
