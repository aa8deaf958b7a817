"""Rotors and options that several test modules build on (imported as ``from rotors import
...``; test modules never import one another)."""

import numpy as np

import mrrotor as mr

STEEL = mr.Material(density=7800.0, youngs_modulus=2.0e11, poisson_ratio=0.3)
FAST = dict(transient_revs=30, record_revs=16, steps_per_rev=64, trace_per_rev=16)
"""Short sweep options for the journal rotor."""

CLEARANCE = 0.42e-3
"""Radial clearance of the rigid rotor's bearings (m)."""


def mr_bearing(current=1.0, **kw):
    """An MR bearing at node 0 without magnetic pull (``kw``: other fields)."""
    args = dict(
        node=0,
        radius=0.03335,
        length=0.02,
        clearance=1e-5,
        viscosity=0.09,
        current=current,
        turns=570,
        yield_coefficient=1e-10,
        permeability=0.0,
    )
    args.update(kw)
    return mr.MRBearing(**args)


def journal_rotor():
    """A light flexible rotor on two short bearings with a central unbalanced disk."""
    shaft = mr.Shaft(element_lengths=[0.1] * 4, outer_diameters=0.02, material=STEEL)
    brg = dict(radius=0.0125, length=0.01, clearance=1e-4, viscosity=0.02)
    return mr.Rotor(
        shafts=[shaft],
        disks=[
            mr.Disk(node=2, mass=2.0, polar_inertia=2e-3, diametral_inertia=1e-3, unbalance=2e-5)
        ],
        bearings=[mr.ShortBearing(node=0, **brg), mr.ShortBearing(node=4, **brg)],
        gravity=9.81,
        damping_beta=1e-4,
    )


def rigid_rotor(unbalance: float = 0.0):
    """A nearly rigid, light rotor on two short bearings (the Lund case of test_bearings)."""
    stiff = mr.Material(density=7800.0, youngs_modulus=1e16, poisson_ratio=0.3)
    d = 0.005
    shaft = mr.Shaft(element_lengths=[0.1, 0.1], outer_diameters=d, material=stiff)
    ms = 7800 * np.pi * d**2 / 4 * 0.2
    brg = dict(radius=0.0115, length=0.014, clearance=CLEARANCE, viscosity=0.2)
    disk = mr.Disk(
        node=1, mass=2.4 - ms, polar_inertia=1e-6, diametral_inertia=1e-6, unbalance=unbalance
    )
    return mr.Rotor(
        shafts=[shaft],
        disks=[disk],
        bearings=[mr.ShortBearing(node=0, **brg), mr.ShortBearing(node=2, **brg)],
        gravity=9.81,
    )


def on_supports(unbalance=2e-5, mass=0.6, k=3e6, c=400.0):
    """The rigid rotor with each bearing in a housing of ``mass`` kg on springs ``k`` (N/m) and
    dampers ``c`` (N s/m) to ground."""
    r = rigid_rotor(unbalance=unbalance)
    data = r.model_dump()
    data["supports"] = [dict(mass=mass, kxx=k, kyy=k, cxx=c, cyy=c) for _ in range(2)]
    for i, b in enumerate(data["bearings"]):
        b["support"] = i
    return mr.Rotor.model_validate(data)
