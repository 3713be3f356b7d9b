"""The KGD verification at the demo's resolution (hfcoupled.verification.KGDVerification): the
coarse version of benchmarks/kgd.py, which runs the same case and two more fluids.

`make demo`'s case, demos/kgd.toml: one wing (the well on the symmetry line x = 0), the seed's
500 cP transition case (E' = 56 GPa, K_IC = 1.70 MPa m^0.5, Q0 = 2e-7 m²/s total, K_m = 1.42),
h = ℓ = 1 cm along the embedded crack line, 40 s: l grows from 0.06 to 0.15 m. Measured (1 rank,
23 steps, about 2 min on a shared core): over the second half, against the transition
solution at the mesh's toughness K_eff = K_IC sqrt(1 + 3h/(8ℓ)), l 3.6 %, w(0) 4.5 %,
p(0) 2.9 %. The verification's own tolerances (issue #4's for the transition: l 5 %, w(0)
10 %) must hold, and p(0) is held to 10 %.

(Until Γ_h's tips followed the damage to its d_c points (fracture.tip_points), this test ran a
mesh twice as coarse, h = ℓ = 2 cm over 80 s: with the fluid reaching the tip, l there is 6.1 %
long, outside the issue's 5 %. On this mesh the 100 cP case has l 6.1 % and the 0.06 cP case
l 14.4 %, or 6.3 % and 5.1 % with fracture.tip_load = "caps": docs/validation.md.)
"""

from pathlib import Path

import numpy as np
import pytest

import hfcoupled
from hfcoupled import config

DEMO = Path(__file__).resolve().parents[1] / "demos" / "kgd.toml"
#: the demo takes about 3 min on 2 ranks of a 2-core machine, past pytest-timeout's default
pytestmark = pytest.mark.timeout(600)


@pytest.fixture(scope="module")
def transition():
    return hfcoupled.run(config.load(DEMO, ["output.plots=false"]), quiet=True)


def test_the_kgd_demo_follows_the_transition_solution(transition):
    summary = transition.summary["verification"]
    assert summary["regime"] == "toughness-viscosity transition"
    assert summary["dimensionless_toughness_K_m"] == pytest.approx(1.424, abs=1e-3)
    assert summary["total_rate_m2_per_s"] == pytest.approx(2e-7, rel=1e-12)  # 2 × the wing's
    errors = summary["max_relative_errors"]
    assert summary["passed"], errors             # l within 5 %, w(0) within 10 %
    assert errors["inlet_net_pressure"] < 0.10
    assert summary["final"]["half_length"] > 0.12  # it grew: from 0.06 m (the cored crack)


def test_the_kgd_demo_conserves_the_fluid_and_grows_steadily(transition):
    ts = transition.timeseries
    assert np.abs(ts.column("mass_balance_error")).max() < 1e-3   # issue #4: every step
    length = ts.column("half_length")
    assert np.all(np.diff(length) >= -0.01 * length[1:])          # l(t) does not shrink
    assert np.array_equal(ts.column("cutbacks"), np.zeros(len(length)))
