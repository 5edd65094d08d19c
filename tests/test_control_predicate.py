"""ConvergenceEstimator: declared soon after settling, never while clearly moving, noise-robust
and scale-free."""

from __future__ import annotations

import numpy as np
import pytest

from cbl.control.predicate import ConvergenceEstimator
from cbl.errors import CblRuntimeError

DT = 0.01  # 100 Hz


def decay(T: float, sigma: float, n: int = 500, scale: float = 1.0, seed: int = 0,
          dims: int = 2) -> np.ndarray:
    """phi of an error decaying as exp(-t/T) (T in ticks) from |e0| = 1, with Gaussian noise
    of ``sigma`` on each error component, times ``scale`` (the potential's units)."""
    rng = np.random.default_rng(seed)
    t = np.arange(n)
    e = np.exp(-t / T)[:, None] / np.sqrt(dims) + sigma * rng.normal(size=(n, dims))
    return scale * 0.5 * np.sum(e * e, axis=1)


def first_converged(phis, **options) -> int | None:
    est = ConvergenceEstimator(**options)
    for i, phi in enumerate(phis):
        est.update(float(phi), DT)
        if est.converged:
            return i
    return None


def settled_at(T: float) -> int:
    """The tick the noise-free error falls to 1% of its start."""
    return int(np.ceil(T * np.log(100)))


@pytest.mark.parametrize("T", [1, 3, 10, 30])
@pytest.mark.parametrize("sigma", [0.0, 0.002, 0.01])
def test_declared_within_a_few_tenths_of_a_second_of_settling(T, sigma):
    i = first_converged(decay(T, sigma, n=800))
    assert i is not None
    assert i <= settled_at(T) + 35  # 0.35 s at 100 Hz


@pytest.mark.parametrize("T", [3, 10, 30, 100])
@pytest.mark.parametrize("sigma", [0.0, 0.002])
def test_not_declared_while_clearly_moving(T, sigma):
    """At the declaration the error is within a few percent of its start, even for a
    controller with a time constant of 1 s."""
    i = first_converged(decay(T, sigma, n=1500))
    assert i is not None
    assert np.exp(-i / T) <= 0.08


@pytest.mark.parametrize("sigma", [0.0, 0.01, 0.02])
def test_a_steady_ramp_is_moving_for_as_long_as_it_lasts(sigma):
    """The error falls 20% of its start per second; noise up to 2% of it on every tick."""
    rng = np.random.default_rng(1)
    n = 400
    e = np.linspace(1.0, 0.2, n) + sigma * rng.normal(size=n)
    assert first_converged(0.5 * e * e) is None


@pytest.mark.parametrize("scale", [1e-3, 6.0, 5e3])
def test_decisions_do_not_depend_on_the_units_of_phi(scale):
    """reach (m^2), touch (N^2) and track (px^2) decide alike on the same shape of motion."""
    base = first_converged(decay(10, 0.002))
    assert first_converged(decay(10, 0.002, scale=scale)) == base
    ramp = 0.5 * np.linspace(1.0, 0.5, 300) ** 2
    assert first_converged(ramp * scale) is None


def test_a_controller_that_starts_settled_in_noise_converges():
    rng = np.random.default_rng(2)
    phis = 0.5 * np.sum((0.01 * rng.normal(size=(200, 2))) ** 2, axis=1)
    i = first_converged(phis)
    assert i is not None and i <= 80  # noise-limited: the 60-tick noise window, then the vote


def test_warmup_holds_convergence_back():
    flat = np.full(100, 3.0)
    assert first_converged(flat, warmup=0) == 7  # the vote filter needs 7 votes
    assert first_converged(flat, warmup=10) == 9  # the 10th sample
    assert first_converged(flat, warmup=40) == 39


def test_undefined_resets_the_estimate():
    est = ConvergenceEstimator()
    for _ in range(60):
        est.update(1.0, DT)
    assert est.converged
    est.update(None, DT)
    assert not est.converged and est.phi_ref == 0.0
    est.update(1.0, DT)
    assert not est.converged


def test_one_outlier_keeps_it_converged_but_a_new_motion_does_not():
    est = ConvergenceEstimator()
    for _ in range(60):
        est.update(1.0, DT)
    est.update(1.5, DT)
    for _ in range(3):
        est.update(1.0, DT)
    assert est.converged
    for phi in decay(10, 0.0, n=10, scale=50.0):  # the target jumped away: moving again
        est.update(float(phi), DT)
    assert not est.converged


def test_dphi_estimates_the_rate():
    est = ConvergenceEstimator()
    for i in range(100):
        est.update(10.0 - 2.0 * i * DT, DT)  # -2 per second
    assert np.isclose(est.dphi, -2.0, rtol=1e-6)
    assert ConvergenceEstimator().dphi == 0.0


def test_absolute_epsilon_is_the_papers_test():
    ramp = 10.0 - 0.05 * np.arange(200) * DT  # -0.05 per second
    assert first_converged(ramp, epsilon_abs=0.1) is not None
    assert first_converged(ramp, epsilon_abs=0.01) is None


def test_exactly_zero_phi_is_converged():
    assert first_converged(np.zeros(30)) == 9


@pytest.mark.parametrize("bad", [dict(lag=0), dict(epsilon=-1.0), dict(release=0.95),
                                 dict(smoothing=0.0), dict(warmup=-1), dict(vote_smoothing=1.0)])
def test_bad_options_are_refused(bad):
    with pytest.raises(CblRuntimeError, match="convergence estimator"):
        ConvergenceEstimator(**bad)


def test_a_potentials_size_caps_the_scale_of_its_rate_test():
    """A touch that struck hard (phi 80) and then crawls at phi ~7, 0.3 per second: still
    against the strike's 1 % per second (0.8), moving against its own size (6: 0.06)."""
    t = np.arange(400)
    phis = 8.0 - 0.003 * t + 72.0 * np.exp(-t / 8.0)
    assert first_converged(phis) is not None
    est = ConvergenceEstimator()
    est.scale = 6.0
    for phi in phis:
        est.update(float(phi), DT)
        assert not est.converged
    assert est.phi_ref == 6.0


def _strike_then_fall(n_strike: int = 50, n_fall: int = 30) -> np.ndarray:
    """A touch (size 6 N^2) whose fingertip struck the ball: phi 50-400 N^2 for half a
    second, a pad off the ball every few ticks, then back at 3 N^2 and still falling 9 N^2/s
    to 0.3, where it holds."""
    rng = np.random.default_rng(3)
    strike = rng.uniform(50.0, 400.0, n_strike)
    strike[::4] = 0.5  # the pad off the ball for a tick
    fall = np.linspace(3.0, 0.3, n_fall)
    still = 0.3 + 0.001 * rng.normal(size=200)
    return np.concatenate([strike, fall, still])


def _first(phis: np.ndarray, **options) -> int | None:
    est = ConvergenceEstimator(**options)
    est.scale = 6.0  # a touch to 2 N on three fingertips
    for i, phi in enumerate(phis):
        est.update(float(phi), DT)
        if est.converged:
            return i
    return None


def test_a_strike_is_not_noise():
    """The noise term must not take a transient far above the potential's own size for its
    noise: after the strike, the touch is declared converged once its phi stops falling, not
    while it still falls 9 N^2/s on the way there (a cap as large as the strike's second
    differences lets them count in full, and the touch converged in the middle of its fall)."""
    phis = _strike_then_fall()
    i = _first(phis)
    assert i is not None and i >= 50 + 30, i
    j = _first(phis, noise_cap=1e9)
    assert j is not None and 50 <= j < 50 + 30, j


def test_noise_cap_must_be_positive():
    with pytest.raises(CblRuntimeError, match="noise_cap"):
        ConvergenceEstimator(noise_cap=0.0)
