"""Print the versions a test run depends on: Python, numpy, scipy and the BLAS and LAPACK they
call (a different OpenBLAS build rounds differently: the tolerances of the suite must not care,
and when a test fails this says what it ran on), and the test tools."""

import importlib.metadata as md
import platform
import sys

import numpy
import scipy
import scipy.linalg  # noqa: F401  (loads scipy's own BLAS)
import threadpoolctl

print(f"Python {sys.version.split()[0]} on {platform.machine()} {platform.system()}")
print(f"numpy {numpy.__version__}, scipy {scipy.__version__}")
for lib in ("numpy", "scipy"):
    cfg = (numpy if lib == "numpy" else scipy).show_config(mode="dicts")
    deps = cfg.get("Build Dependencies", {})
    for part in ("blas", "lapack"):
        d = deps.get(part, {})
        print(f"  {lib} built with {part}: {d.get('name', '?')} {d.get('version', '?')}")
for info in threadpoolctl.threadpool_info():
    print(
        f"  loaded {info['user_api']}: {info['internal_api']} {info.get('version')} "
        f"({info.get('architecture', '?')} kernels, {info['num_threads']} threads) "
        f"{info['filepath']}"
    )
for name in ("pytest", "pytest-xdist", "pytest-randomly", "hypothesis"):
    print(f"{name} {md.version(name)}")
