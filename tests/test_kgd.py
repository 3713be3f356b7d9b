"""The KGD verification at coarse resolution (hfcoupled.verification.KGDVerification): the
coarse version of benchmarks/kgd.py.

One wing (the well on the symmetry line x = 0), the seed's 500 cP transition case (E' = 56 GPa,
K_IC = 1.70 MPa m^0.5, Q0 = 2e-7 m²/s total, K_m = 1.42) on a mesh twice as coarse as the
demo's: ℓ = h = 2 cm along the embedded crack line, an initial crack of 5ℓ at 0.7 of its
breakdown pressure, 80 s: l grows from 0.12 to 0.25 m (12 ℓ). Measured (1 rank, 14 steps,
about 2 min on a shared core): over the second half, against the transition solution at the
mesh's toughness K_eff = K_IC sqrt(1 + 3h/(8ℓ)), l 2.7 %, w(0) 4.0 %, p(0) 8.0 %; against the
nominal K_IC l 5.4 %, w(0) 3.3 %, p(0) 4.3 %. The verification's own tolerances (issue #4's for
the transition: l 5 %, w(0) 10 %) hold already at this resolution, and p(0) is held to 12 %.
"""

import math

import numpy as np
import pytest

import hfcoupled
from hfcoupled import config

ELL = 0.02      # m: ℓ = h along the crack line
HEIGHT = 2.0    # m (the domain is HEIGHT/2 wide: the half plane x >= 0)


def one_wing(viscosity=0.5, end=80.0):
    a0, toughness = 5 * ELL, 1.7e6
    y = HEIGHT / 2
    return {
        "case": {"name": "coarse KGD, one wing", "benchmark": "kgd"},
        "domain": {"width": HEIGHT / 2, "height": HEIGHT, "mesh_size": HEIGHT / 10,
                   "refinements": [{"start": [0.0, y], "end": [25 * ELL, y],
                                    "mesh_size": ELL, "width": 3 * ELL, "embed": True}]},
        "rock": {"young_modulus": 52.5e9, "poisson_ratio": 0.25, "biot_coefficient": 0.0,
                 "fracture_toughness": toughness, "permeability": 1e-20},
        "damage": {"model": "local", "length_scale": ELL,
                   "initial_cracks": [{"start": [0.0, y], "end": [a0, y]}]},
        "fracture": {"flow": "lubrication",
                     "initial_pressure": 0.7 * toughness / math.sqrt(math.pi * a0)},
        "fluid": {"viscosity": viscosity},
        "wells": [{"position": [0.0, y], "rate": 1e-7}],
        "time": {"end": end, "dt": end / 20, "dt_max": end / 10, "dt_growth": 1.1,
                 "scheme": "backward_euler"},
        "boundary": {"left": {"mechanical": "roller"}, "bottom": {"mechanical": "roller"}},
        "output": {"plots": False},
    }


@pytest.fixture(scope="module")
def transition():
    return hfcoupled.run(config.from_dict(one_wing()), quiet=True)


def test_coarse_kgd_transition_follows_the_solution(transition):
    summary = transition.summary["verification"]
    assert summary["regime"] == "toughness-viscosity transition"
    assert summary["dimensionless_toughness_K_m"] == pytest.approx(1.424, abs=1e-3)
    assert summary["total_rate_m2_per_s"] == pytest.approx(2e-7, rel=1e-12)  # 2 × the wing's
    errors = summary["max_relative_errors"]
    assert summary["passed"], errors             # l within 5 %, w(0) within 10 %
    assert errors["inlet_net_pressure"] < 0.12
    final = summary["final"]["half_length"]
    assert final > 2 * 5 * ELL                   # it grew: from 0.12 m (the cored crack)


def test_coarse_kgd_conserves_the_fluid_and_grows_steadily(transition):
    ts = transition.timeseries
    assert np.abs(ts.column("mass_balance_error")).max() < 1e-3   # issue #4: every step
    length = ts.column("half_length")
    assert np.all(np.diff(length) >= -0.01 * length[1:])          # l(t) does not shrink
    assert np.array_equal(ts.column("cutbacks"), np.zeros(len(length)))
