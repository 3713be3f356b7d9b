"""The staggered (u, p_m) ↔ d loop's budget (coupling.staggered), on stand-ins for the problem
and the damage field: damage.max_iterations bounds the iterations on one Γ_h, each rebuild or
move of Γ_h starts a new count, and at most coupling.FRACTURE_UPDATES of them make a step.

The stand-in damage needs a fixed number of iterations to settle after each change of Γ_h, as
the toughness-dominated KGD crack's did (76, then 176 after a rebuild, at h = ℓ = 1 cm), so
a budget on the whole step fails where one per Γ_h converges.
"""

from types import SimpleNamespace

import numpy as np
import pytest

from hfcoupled import coupling
from hfcoupled.poroelasticity import StepReport


class Damage:
    """Settles (max |Δd| = 0) after ``settle`` iterations on each Γ_h (a list: on the first,
    second, ... Γ_h of the step)."""

    def __init__(self, settle: int | list[int]):
        self.settle = list(settle) if isinstance(settle, list) else [settle] * 100
        self.since_break, self.commits = 0, 0
        self.d = SimpleNamespace(x=SimpleNamespace(array=np.zeros(3)))  # a dolfinx Function's

    def solve(self) -> int:
        self.since_break += 1
        return 1

    def max_change(self, previous) -> float:
        return 0.0 if self.since_break >= self.settle[0] else 1e-2

    def break_along(self, segments, core) -> None:
        self.since_break = 0  # the new Γ_h's load moves the damage again
        self.settle.pop(0)

    def commit(self) -> None:
        self.commits += 1


class Problem:
    """Γ_h grows at the first ``growths`` convergences of the damage."""

    core = None

    def __init__(self, growths: int):
        self.growths = growths

    def resolve(self) -> StepReport:
        return StepReport(linear_iterations=1, solves=1)

    def update_fracture(self) -> bool:
        self.growths -= 1
        return self.growths >= 0

    def broken_segments(self):
        return []


def step(settle: int | list[int], growths: int, max_iterations: int = 200) -> tuple[StepReport, Damage]:
    damage = Damage(settle)
    report = coupling.staggered(Problem(growths), damage,
                                lambda: StepReport(linear_iterations=1, solves=1),
                                tolerance=1e-4, max_iterations=max_iterations)
    return report, damage


def test_each_rebuild_of_the_fracture_starts_a_new_count():
    report, damage = step(settle=150, growths=2)   # 3 × 150 > 200, each 150 <= 200
    assert report.staggered_iterations == 3 * 150
    assert report.damage_iterations == 3 * 150
    assert damage.commits == 1


def test_damage_that_does_not_settle_on_one_fracture_fails_the_step():
    with pytest.raises(RuntimeError, match=r"did not converge in 200 iterations \(last"):
        step(settle=201, growths=0)
    with pytest.raises(RuntimeError, match="did not converge in 200 iterations on this Γ_h"):
        step(settle=[76, 201], growths=1)


def test_a_fracture_that_keeps_changing_fails_the_step():
    report, _ = step(settle=1, growths=coupling.FRACTURE_UPDATES)  # the most: converges
    assert report.staggered_iterations == coupling.FRACTURE_UPDATES + 1
    with pytest.raises(RuntimeError, match=f"rebuilt or moved more than {coupling.FRACTURE_UPDATES} "):
        step(settle=1, growths=coupling.FRACTURE_UPDATES + 1)


def test_each_fracture_gets_a_fresh_anderson_history(monkeypatch):
    """Anderson's restarts switch it off for the rest of one Γ_h only: a rebuilt Γ_h is a new
    fixed-point map and starts with a new history (it stayed off before)."""
    made = []

    class Recorder:
        def __init__(self, field, depth):
            self.restarts, self.updates = 0, 0
            made.append(self)

        def update(self, iterate, value, change):
            self.updates += 1
            self.restarts += 1  # every iterate a restart: off after RESTARTS + 1 of them

    monkeypatch.setattr(coupling, "_Anderson", Recorder)
    damage = Damage(settle=20)
    coupling.staggered(Problem(growths=2), damage, lambda: StepReport(linear_iterations=1, solves=1),
                       tolerance=1e-4, max_iterations=200, acceleration_depth=2)
    assert len(made) == 3  # the step's start and two rebuilds
    assert [a.updates for a in made] == [coupling.RESTARTS + 1] * 3


def test_one_pass_solves_the_damage_once_and_ends_on_its_fracture():
    """damage.staggering = "one_pass": one damage solve whatever its change (this stand-in
    never settles), then (u, p_m[, p_f]) again; Γ_h rebuilt once if the ridge grew, and solved
    again on it; the damage committed once."""
    for growths, solves in ((0, 2), (1, 3)):
        damage = Damage(settle=10**6)
        counted = []
        problem = Problem(growths)
        problem.resolve = lambda: counted.append(1) or StepReport(linear_iterations=1, solves=1)
        report = coupling.staggered(problem, damage,
                                    lambda: StepReport(linear_iterations=1, solves=1),
                                    tolerance=1e-4, max_iterations=1, one_pass=True)
        assert report.staggered_iterations == report.damage_iterations == 1
        assert 1 + len(counted) == solves == report.solves
        assert damage.commits == 1
        assert damage.since_break == (0 if growths else 1)  # broken along the new Γ_h
