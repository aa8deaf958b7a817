"""The benchmark scripts the docs tests run (imported as ``from scripts import bench``; test
modules never import one another)."""

from __future__ import annotations

import importlib.util
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def bench(name: str):
    """The module of ``benches/<name>.py``, loaded from its file (benches are no package)."""
    spec = importlib.util.spec_from_file_location(name, ROOT / "benches" / f"{name}.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module
