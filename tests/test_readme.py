"""The README's Python examples run as printed (with smaller sweeps)."""

import re
from pathlib import Path

import pytest

README = Path(__file__).resolve().parents[1] / "README.md"

# the README's sweep sizes, cut down so that the examples run in seconds
SHORTER = {
    "np.linspace(0.1e-6, 12e-6, 60)": "np.linspace(0.1e-6, 12e-6, 3)",
    "speeds=np.linspace(50, 600, 30)": "speeds=np.linspace(50, 600, 3)",
    "duration=5.0": "duration=0.5",
    "end_speed=2 * np.pi * 75, duration=6.0": "end_speed=2 * np.pi * 20, duration=0.3",
}


def test_the_readme_python_examples_run(tmp_path, monkeypatch):
    pytest.importorskip("matplotlib")
    pytest.importorskip("zarr")
    import matplotlib

    matplotlib.use("Agg")
    blocks = re.findall(r"```python\n(.*?)```", README.read_text(), re.S)
    assert len(blocks) >= 2
    code = "\n".join(blocks)
    for long, short in SHORTER.items():
        assert long in code, f"README example changed: {long!r} not found"
        code = code.replace(long, short)
    monkeypatch.chdir(README.parent)  # the ROSS fixture path is relative to the repository
    code = code.replace('store="sweep.zarr"', f'store="{tmp_path / "sweep.zarr"}"')
    namespace: dict = {}
    exec(compile(code, str(README), "exec"), namespace)
    api = namespace["api"]
    # the shaft's first forward critical speed, inside the README's printed range
    assert 2500 < float(api.critical_speed_rpm[0]) < 3500
    assert namespace["ross"].n_nodes > 2
