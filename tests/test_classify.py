"""Classification of steady responses against maps whose dynamics is known."""

import numpy as np
import pytest

from mrrotor.analysis import classify, dominant_lines, full_spectrum, period_of, spectrum
from mrrotor.analysis.classify import zero_one_test


def logistic(r, n=600, x0=0.3, skip=2000):
    x = x0
    for _ in range(skip):
        x = r * x * (1 - x)
    out = np.empty(n)
    for i in range(n):
        x = r * x * (1 - x)
        out[i] = x
    return out


@pytest.mark.parametrize("r,period", [(2.8, 1), (3.2, 2), (3.5, 4), (3.56, 8)])
def test_logistic_periods(r, period):
    pts = logistic(r)
    c = classify(pts[:, None])
    assert c.regime == "periodic"
    assert c.period == period == period_of(pts)


def test_logistic_chaos():
    c = classify(logistic(3.9)[:, None])
    assert c.regime == "chaotic"
    assert c.k01 > 0.8


def test_quasi_periodic_circle_rotation():
    golden = (np.sqrt(5) - 1) / 2
    k = np.arange(600)
    pts = np.stack([np.cos(2 * np.pi * golden * k), np.sin(2 * np.pi * golden * k)], axis=1)
    c = classify(pts)
    assert c.regime == "quasi-periodic"
    assert c.period == 0
    assert c.k01 < 0.2
    assert zero_one_test(pts[:, 0]) < 0.2


def test_failed_and_short():
    assert classify(np.array([[np.nan, 0.0]])).regime == "failed"
    assert classify(np.random.default_rng(0).normal(size=(10, 2))).regime == "undetermined"


def test_spectrum_amplitudes_and_orders():
    dt, n = 1e-3, 8000  # an integer number of revolutions, as steady records are
    t = np.arange(n) * dt
    f1 = 25.0
    x = 2.0 * np.cos(2 * np.pi * f1 * t) + 0.5 * np.cos(2 * np.pi * 2 * f1 * t + 0.3)
    f, a = spectrum(x, dt)
    lines = dominant_lines(f, a, speed_hz=f1, n=2)
    assert lines[0][1] == pytest.approx(1.0, abs=0.01)
    assert lines[0][2] == pytest.approx(2.0, rel=1e-6)
    assert lines[1][1] == pytest.approx(2.0, abs=0.01)
    assert lines[1][2] == pytest.approx(0.5, rel=1e-6)


def test_full_spectrum_separates_forward_and_backward():
    dt, n = 1e-3, 4096
    t = np.arange(n) * dt
    w = 2 * np.pi * 40.0
    # forward circle radius 1 plus backward circle radius 0.3
    x = np.cos(w * t) + 0.3 * np.cos(w * t)
    y = np.sin(w * t) - 0.3 * np.sin(w * t)
    f, a = full_spectrum(x, y, dt)
    i_f = np.argmin(np.abs(f - 40.0))
    i_b = np.argmin(np.abs(f + 40.0))
    assert a[i_f] == pytest.approx(1.0, rel=0.03)
    assert a[i_b] == pytest.approx(0.3, rel=0.03)


def test_spectral_lines_separate_quasi_periodic_from_chaotic_traces():
    from mrrotor.analysis.classify import line_fraction

    t = np.arange(4096) / 32.0  # 32 samples per revolution, 128 revolutions
    qp = np.cos(2 * np.pi * t) + 0.7 * np.cos(2 * np.pi * (np.sqrt(5) - 1) / 2 * t + 0.3)
    pts = np.stack([qp[::32], qp[8::32]], axis=1)
    assert line_fraction(qp) > 0.99
    assert classify(pts, trace=qp).regime == "quasi-periodic"
    chaos = logistic(3.9, n=4096)
    assert line_fraction(chaos) < 0.5
    assert classify(chaos[::32, None], trace=chaos).regime == "chaotic"
