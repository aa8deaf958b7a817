"""The continuation plot: line style changes at the located special point, repeats drawn once."""

from types import SimpleNamespace

import numpy as np

from mrrotor.plots import branches


def test_segments_meet_at_the_located_point():
    p = np.array([0.0, 1.0, 2.0, 3.0, 4.0])
    v = np.array([0.0, 10.0, 20.0, 30.0, 40.0])
    stable = np.array([True, True, False, False, True])
    runs = branches._branch_segments(p, v, stable, {1: (1.25, 12.5)})
    assert [r[2] for r in runs] == [True, False, True]
    # the stable run ends at the special point, not at the first unstable point
    np.testing.assert_array_equal(runs[0][0], [0.0, 1.0, 1.25])
    np.testing.assert_array_equal(runs[1][0], [1.25, 2.0, 3.0, 3.5])
    np.testing.assert_array_equal(runs[1][1], [12.5, 20.0, 30.0, 35.0])  # no point there: halfway
    np.testing.assert_array_equal(runs[2][0], [3.5, 4.0])
    # every branch point is drawn once, in order
    inner = np.concatenate([runs[0][0][:-1], runs[1][0][1:-1], runs[2][0][1:]])
    np.testing.assert_array_equal(inner, p)
    assert branches._branch_segments(p[:1], v[:1], stable[:1], {})[0][2]


def test_special_points_seen_twice_are_drawn_once():
    def sp(kind, value, branch=0):
        return SimpleNamespace(kind=kind, parameter=value, branch=branch)

    pts = [sp("hopf", 382.4291), sp("hopf", 382.4291 * (1 + 1e-12)), sp("fold", 382.4291)]
    pts.append(sp("hopf", 382.4291, branch=1))
    out = branches._distinct(pts)
    assert [(s.kind, s.branch) for s in out] == [("hopf", 0), ("fold", 0), ("hopf", 1)]
