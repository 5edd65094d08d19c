"""The paper's Fig. 5 claims, in small: staged, concurrent and flat REACHTOUCH learning on the
kinematic Dexter (programs/experiments.cbl, 3 trials of 90 episodes each).

What is asserted is what this implementation reproduces (measured over 6 trials x 200 episodes,
see docs/measurements.md): with the same amount of experience in the rich context, the staged
learner, which brings the declarative policy of its constrained stage, is ahead of the
concurrent one, who learns both policies at once; and the flat learner is last. (By absolute
episode the concurrent learner catches up with the staged one within about 30 episodes, sooner
than the paper's ~50; that is not asserted.)"""

from __future__ import annotations

import numpy as np
import pytest

from cbl.lang.load import load_program
from cbl.learn.curves import curve_of, shared_optima
from cbl.learn.plan import plan_of
from cbl.learn.trial import run_trial
from cbl.plants import make_plant, run_params

pytestmark = pytest.mark.slow

TRIALS, EPISODES, SWITCH = 3, 90, 30


@pytest.fixture(scope="module")
def curves(programs_dir):
    checked = load_program(programs_dir / "experiments.cbl")
    plant = make_plant("kinematic", checked.robot)
    params = run_params("kinematic", checked.robot)
    docs = {name: [run_trial(checked, plan_of(checked.experiments[name], seed=0, trial=t,
                                              episodes=EPISODES), plant, params=params)
                   for t in range(TRIALS)]
            for name in ("staged", "concurrent", "flat")}
    optima = shared_optima(docs, {n: checked.experiments[n].program for n in docs})
    return {name: curve_of(name, ds, 0.2, optima[name][0]).mean for name, ds in docs.items()}


def test_staged_is_ahead_of_concurrent_for_the_same_rich_experience(curves):
    staged = curves["staged"][SWITCH:SWITCH + 30].mean()
    concurrent = curves["concurrent"][:30].mean()
    assert staged > concurrent + 0.05, (staged, concurrent)


def test_the_constrained_stage_learns_its_policy(curves):
    assert curves["staged"][SWITCH - 10:SWITCH].mean() > 0.6


def test_flat_is_last(curves):
    flat = np.nanmean(curves["flat"])
    assert flat < np.nanmean(curves["staged"]) - 0.1 and flat < np.nanmean(curves["concurrent"]) - 0.1
