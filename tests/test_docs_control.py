"""docs/control.md quotes what docs/control_example.py prints, and the script draws its figure:
run here, every line it prints must be in the page, and the figure is written."""

from __future__ import annotations

import importlib.util
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
DOC = (ROOT / "docs" / "control.md").read_text()


def _example():
    spec = importlib.util.spec_from_file_location(
        "control_example", ROOT / "docs" / "control_example.py"
    )
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_page_quotes_the_example_and_the_figure_is_drawn(tmp_path):
    figure = tmp_path / "amb_sensitivity.png"
    lines = _example().main(figure)
    assert figure.stat().st_size > 10_000
    missing = [line for line in lines if line not in DOC]
    assert not missing, missing
