"""Convergence of a running controller: is |dphi/dt| <= eps, robustly to noise?

The shape follows the authors' estimator (notes/control-basis-reference.md): dphi/dt over a
lag window, smoothed by an exponential moving average, a per-tick convergence vote that is
itself filtered, and a warm-up. What is ours:

Scale-free tolerance. phi's units differ by potential (reach m^2 ~ 0.05, touch N^2 ~ 6, track
px^2 ~ 5000), so by default the vote is

    |dphi/dt| <= max(epsilon * phi_ref, noise * rate_noise)   or   phi <= floor * phi_ref

with ``phi_ref`` the largest phi since the estimate began (the phi at activation, unless the
target moved away), ``epsilon`` a relative rate (1/s), and ``rate_noise`` the estimated
standard deviation of the windowed rate due to signal noise (from the RMS of phi's second
differences, which a smooth trend hardly moves): a controller whose phi moves less than its noise over the window has settled, even
when it started settled (phi_ref at the noise level). ``phi <= floor_abs`` also votes yes
(phi = 0 exactly). Give ``epsilon_abs`` for the paper's absolute test |dphi/dt| <= eps instead.

Filtering. The vote v in {0, 1} enters b <- vote_smoothing * b + (1 - vote_smoothing) * v;
converged turns on when b >= threshold and off again when b < release (hysteresis: one noisy
tick does not flip it), and never during the first ``warmup`` ticks of an estimate.

Defaults at 100 Hz with the default composite (gain 1): convergence is declared about 0.2-0.3 s
after the error settles.
"""

from __future__ import annotations

import math


class ConvergenceEstimator:
    """The convergence predicate's estimate for one controller.

    ``epsilon``: relative rate tolerance, per second, as a fraction of phi_ref (0.01).
    ``epsilon_abs``: absolute rate tolerance in phi units per second; replaces the relative
    and noise terms when given (None).
    ``noise``: how many standard deviations of the smoothed rate's noise count as still (3.0).
    ``floor``: phi <= floor * phi_ref votes converged (1e-6). ``floor_abs``: phi <= floor_abs
    votes converged (1e-12).
    ``lag``: window of the rate estimate, in ticks (20). ``smoothing``: EMA weight of the
    newest rate estimate (0.3). ``noise_smoothing``: EMA weight for the noise estimate (0.05).
    ``vote_smoothing``: the vote filter's factor b (0.8). ``threshold`` / ``release``: the
    filtered vote that turns converged on / off (0.9 / 0.5). ``warmup``: ticks before
    convergence may be declared (10).
    """

    def __init__(self, epsilon: float = 0.01, epsilon_abs: float | None = None,
                 noise: float = 3.0, floor: float = 1e-6, floor_abs: float = 1e-12,
                 lag: int = 20, smoothing: float = 0.3, noise_smoothing: float = 0.05,
                 vote_smoothing: float = 0.8, threshold: float = 0.9, release: float = 0.5,
                 warmup: int = 10):
        _check(epsilon >= 0, "epsilon must be >= 0")
        _check(epsilon_abs is None or epsilon_abs >= 0, "epsilon_abs must be >= 0")
        _check(noise >= 0 and floor >= 0 and floor_abs >= 0, "noise and floors must be >= 0")
        _check(isinstance(lag, int) and lag >= 1, "lag must be an integer >= 1")
        _check(0 < smoothing <= 1 and 0 < noise_smoothing <= 1, "smoothings must be in (0, 1]")
        _check(0 <= vote_smoothing < 1, "vote_smoothing must be in [0, 1)")
        _check(0 < release <= threshold <= 1, "need 0 < release <= threshold <= 1")
        _check(isinstance(warmup, int) and warmup >= 0, "warmup must be an integer >= 0")
        self.epsilon, self.epsilon_abs, self.noise = epsilon, epsilon_abs, noise
        self.floor, self.floor_abs = floor, floor_abs
        self.lag, self.smoothing, self.noise_smoothing = lag, smoothing, noise_smoothing
        self.vote_smoothing, self.threshold, self.release = vote_smoothing, threshold, release
        self.warmup = warmup
        self._window = [0.0] * (lag + 1)
        self.reset()

    def reset(self) -> None:
        """Forget everything: a new activation or a reference that came back."""
        self._n = 0  # defined samples since reset
        self._dphi = 0.0
        self._d2sq = 0.0
        self._last = self._last2 = 0.0
        self._vote = 0.0
        self._converged = False
        self.phi_ref = 0.0

    @property
    def dphi(self) -> float:
        """The smoothed estimate of dphi/dt (phi units per second); 0 before two samples."""
        return self._dphi

    @property
    def converged(self) -> bool:
        return self._converged

    @property
    def tolerance(self) -> float:
        """The rate tolerance the vote uses now."""
        if self.epsilon_abs is not None:
            return self.epsilon_abs
        # white noise of std s on phi: rms(d2) = sqrt(6) s; the windowed rate's std is
        # sqrt(2) s / (k dt) = rms(d2) / (sqrt(3) k dt)
        # and the EMA of nearly independent windows shrinks it by sqrt(a / (2 - a))
        if self._n <= 2:
            return self.epsilon * self.phi_ref
        a = self.smoothing
        rate_noise = math.sqrt(self._d2sq / 3.0 * a / (2.0 - a)) / (self._span() * self._dt)
        return max(self.epsilon * self.phi_ref, self.noise * rate_noise)

    def _span(self) -> int:
        return min(self._n - 1, self.lag)

    def update(self, phi: float | None, dt: float) -> None:
        """One control tick: phi now (``None``: the reference is undefined), dt seconds."""
        if phi is None or not math.isfinite(phi):
            self.reset()
            return
        self._dt = dt
        w = self._window
        w[self._n % len(w)] = phi
        self._n += 1
        if phi > self.phi_ref:
            self.phi_ref = phi
        if self._n > 1:
            k = self._span()
            raw = (phi - w[(self._n - 1 - k) % len(w)]) / (k * dt)
            self._dphi = raw if self._n == 2 else self._dphi + self.smoothing * (raw - self._dphi)
        if self._n > 2:
            # second differences: white noise shows in them, a smooth trend hardly does
            d2sq = (phi - 2.0 * self._last + self._last2) ** 2
            a = self.noise_smoothing
            self._d2sq = d2sq if self._n == 3 else self._d2sq + a * (d2sq - self._d2sq)
        self._last2, self._last = self._last, phi
        self._vote_on(self._votes(phi))

    def _votes(self, phi: float) -> bool:
        if phi <= self.floor_abs or phi <= self.floor * self.phi_ref:
            return True
        return self._n > 1 and abs(self._dphi) <= self.tolerance

    def _vote_on(self, vote: bool) -> None:
        b = self.vote_smoothing
        self._vote = b * self._vote + (1.0 - b) * (1.0 if vote else 0.0)
        if self._n < self.warmup:
            self._converged = False
        elif self._converged:
            self._converged = self._vote >= self.release
        else:
            self._converged = self._vote >= self.threshold


def _check(ok: bool, why: str) -> None:
    if not ok:
        from cbl.errors import CblRuntimeError

        raise CblRuntimeError(f"convergence estimator: {why}")
