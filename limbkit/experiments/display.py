"""How a notebook shows a table's numbers for reading (the table in code keeps them in full)."""

from __future__ import annotations

import numpy as np


def readable_value(value) -> str:
    """A number to 4 significant digits, a tuple or list of them joined by ``" / "``, anything else as ``str``."""
    if isinstance(value, (tuple, list)):
        return " / ".join(readable_value(v) for v in value)
    if isinstance(value, (int, float, np.number)) and not isinstance(value, bool):
        return f"{float(value):.4g}"
    return str(value)
