"""matplotlib (the backend chosen once) and what the figures share: axes style, units, the
model and clearance a result carries."""

from __future__ import annotations

from .._extras import require

matplotlib = require("matplotlib", "plot")
matplotlib.use("Agg", force=False)
import matplotlib.pyplot as plt  # noqa: E402, F401  (the figures import it from here)
import numpy as np  # noqa: E402

RPM = 60.0 / (2.0 * np.pi)


def _style(ax):
    ax.grid(True, alpha=0.3)
    return ax


UM = 1e6


def _model(ds) -> dict:
    import json

    try:
        return json.loads(ds.attrs.get("model", "{}"))
    except (TypeError, ValueError):
        return {}


def _clearance(ds, node) -> float | None:
    """Radial clearance (m) of a film bearing at ``node`` of the result's model, if any."""
    for b in _model(ds).get("bearings", []):
        if b.get("node") == node and b.get("clearance"):
            return float(b["clearance"])
    return None


def _speed_text(w: float) -> str:
    return f"{w:.4g} rad/s ({w * RPM:.0f} rpm)"
