"""Griffith on a coarse mesh: a crack band starts to grow under tension and under pressure.

The coarse version of benchmarks/griffith.py: a quarter of the plate (the crack on both its
symmetry lines, so its damage band stays symmetric), a/ℓ = 20, h/ℓ = 1 under remote tension
(10k dofs) and h/ℓ = 1/2 under crack pressure (12k dofs; on h = ℓ the smeared pressure work
delays the onset by 9 %, see docs/validation.md). The onset must lie within the issue's 5 % of
Griffith's σ_c = sqrt(E' G_c,eff/(π a))/F with the mesh's effective toughness G_c,eff =
G_c (1 + 3h/(8ℓ)) — 17 % (h = ℓ) and 9 % (h = ℓ/2) above the plain σ_c, so a wrong toughness
correction, load or pressure work fails it (a factor 2 in G_c moves σ_c by 41 %) — and the
crack must have grown along its line, not across it.
"""

import math

import numpy as np
import pytest

import hfcoupled
from hfcoupled import analytical, config
from hfcoupled.metrics import PointSampler

A, ELL = 0.1, 0.005                  # m: half-length, ℓ
MESH = {"tension": ELL, "pressure": ELL / 2}  # m: h in the band
#: the pressure run takes about 95 s on 2 ranks of an idle 2-core machine, near pytest-timeout's
#: default of 180 s once its forms compile (a fresh clone) and another job shares the cores
pytestmark = pytest.mark.timeout(400)
E_PRIME = 1e10 / (1 - 0.2**2)
PLAIN = analytical.griffith_critical_stress(E_PRIME, 100.0, A)


def griffith(loading):
    table = {
        "case": {"benchmark": "griffith"},
        "domain": {"width": 0.5, "height": 0.5, "mesh_size": 0.05,
                   "refinements": [{"start": [0.0, 0.0], "end": [2 * A, 0.0],
                                    "mesh_size": MESH[loading],
                                    "width": 3 * ELL}]},
        "rock": {"young_modulus": 1e10, "poisson_ratio": 0.2, "biot_coefficient": 0.0,
                 "critical_energy_release_rate": 100.0, "tensile_strength": 5e6},
        "damage": {"model": "local", "length_scale": ELL, "acceleration_depth": 3,
                   "initial_cracks": [{"start": [0.0, 0.0], "end": [A, 0.0]}],
                   # a quarter of the whole crack's lengths: growth a/4 per step, and stop
                   # once the crack has grown by 2a (the band widens as well)
                   "max_crack_growth": A / 16,
                   "stop_crack_length": (2 * A + math.pi * ELL / 2 + 2 * A) / 4,
                   "max_iterations": 1000},
        "time": {"end": 20.0, "dt": 1.0, "dt_min": 1 / 16},
        "boundary": {"bottom": {"mechanical": "roller"}, "left": {"mechanical": "roller"},
                     "top": {"mechanical": "traction"}},
        "output": {"plots": False},
    }
    if loading == "tension":
        table["boundary"]["top"].update(normal_stress=-0.7 * PLAIN,
                                        normal_stress_rate=-0.05 * PLAIN)
    else:
        table["boundary"]["top"]["mechanical"] = "free"
        table["damage"].update(crack_pressure=0.7 * PLAIN, crack_pressure_rate=0.05 * PLAIN)
    return hfcoupled.run(config.from_dict(table), quiet=True)


@pytest.mark.parametrize("loading", ["tension", "pressure"])
def test_crack_band_starts_to_grow_at_the_griffith_load(loading):
    result = griffith(loading)
    v = result.summary["verification"]
    assert v["propagated"] is True and v["copies_of_the_domain"] == 4
    assert result.summary["stopped_at_crack_length"]
    lower, upper = v["onset_load_lower_Pa"], v["onset_load_upper_Pa"]
    assert upper - lower < 0.0035 * PLAIN  # bracketed by the growth cap: 1/16 of a 5 % step
    critical = v["critical_stress_Pa"]
    h_over_ell = MESH[loading] / ELL
    assert critical == pytest.approx(PLAIN * math.sqrt(1 + 3 * h_over_ell / 8)
                                     / v["width_factor"], rel=1e-12)
    assert 0.95 * critical < lower < upper < 1.05 * critical, (lower, upper, critical)
    assert v["passed"] is True
    # the tip stood still before the onset and ran in its step, along the line, not across it
    tips = result.timeseries.column("crack_tip")
    assert tips[:-1] == pytest.approx([A] * (len(tips) - 1), abs=0.01 * A)
    assert v["final_tip_m"] == tips[-1] > 1.125 * A
    sampler = PointSampler(result.problem.domain.mesh, [[1.1 * A, 0.0], [0.5 * A, 6 * ELL]])
    d = sampler(result.problem.damage)
    assert d[0] > 0.95 and d[1] < 0.01, d
