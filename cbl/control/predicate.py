"""Convergence of a running controller: is |dphi/dt| <= eps, robustly to noise?

The shape follows the authors' estimator (notes/control-basis-reference.md): dphi/dt over a
lag window, smoothed by an exponential moving average, a per-tick convergence vote that is
itself filtered, and a warm-up. What is ours:

Scale-free votes. phi's units differ by potential (reach m^2 ~ 0.05, touch N^2 ~ 6, track
px^2 ~ 5000), so no absolute eps fits all. A tick votes "converged" when any of

1. |dphi/dt| <= epsilon * phi_ref: phi_ref is the largest phi since the estimate began (the
   phi at activation, unless the target moved away), epsilon a relative rate per second.
   ``scale`` caps phi_ref: the potential's own size where it has one (a fixed reference r:
   phi with the signal at zero, 1/2 |r|^2), so a touch that struck the ball at 8 N is judged
   at the size of its 2 N goal, not of the strike;
2. phi <= floor * phi_ref, or phi <= floor_abs (phi = 0 exactly);
3. phi stayed within its own noise: both the short smoothed rate and the rate over the longer
   ``noise_lag`` window are within ``noise`` standard deviations of what white noise on phi
   would give (the noise estimated from phi's second differences, which a smooth trend hardly
   moves). This is what lets a noisy controller that started settled (phi_ref at the noise
   level), or that settled on a nonzero phi (an unreachable target), converge. The price: a
   motion smaller than ~3 noise standard deviations over ``noise_lag`` ticks counts as still.
   A transient is not noise: a second difference larger than ``noise_cap`` times the
   potential's own size (``scale``, where it has one) counts as that large. A fingertip that
   struck the ball at 30 N (a touch's phi ~400 against its size of 6 N^2) left the noise
   estimate at ~10 N^2 for seconds, and the noise term then declared the touch converged
   while its phi still fell 9 N^2/s, the thumb at 1.3 N of its 2.

With ``epsilon_abs`` the vote is the paper's absolute test |dphi/dt| <= epsilon_abs (plus 2).

Filtering. The vote v in {0, 1} enters b <- vote_smoothing * b + (1 - vote_smoothing) * v;
converged turns on when b >= threshold and off again when b < release (hysteresis: one noisy
tick does not flip it), and never during the first ``warmup`` ticks of an estimate.

At 100 Hz with the defaults, a controller that settles quickly is declared converged about
0.1-0.3 s after its error settles; one that crawls (time constant 1 s) at about 6% of its
starting error; a noise-limited one about 0.6 s after it settles.
"""

from __future__ import annotations

import math


class ConvergenceEstimator:
    """The convergence predicate's estimate for one controller.

    ``epsilon``: relative rate tolerance, per second, as a fraction of phi_ref (0.01).
    ``epsilon_abs``: absolute rate tolerance in phi units per second; replaces the relative
    and noise terms when given (None).
    ``noise``: how many standard deviations of noise a still phi's rate may show (3.0).
    ``floor``: phi <= floor * phi_ref votes converged (1e-6). ``floor_abs``: phi <= floor_abs
    votes converged (1e-12).
    ``lag``: window of the rate estimate, in ticks (10). ``smoothing``: EMA weight of the
    newest rate estimate (0.5). ``noise_lag``: the longer window over which a phi must stay
    within its noise to count as still by the noise term (60). ``noise_smoothing``: EMA weight
    of the noise estimate (0.05). ``noise_cap``: the largest second difference the noise
    estimate takes, as a fraction of ``scale`` (0.1; none while ``scale`` is infinite).
    ``vote_smoothing``: the vote filter's factor b (0.7).
    ``threshold`` / ``release``: the filtered vote that turns converged on / off (0.9 / 0.2:
    on after 7 straight votes, off after 5 straight votes against).
    ``warmup``: ticks before convergence may be declared (10).
    """

    def __init__(self, epsilon: float = 0.01, epsilon_abs: float | None = None,
                 noise: float = 3.0, floor: float = 1e-6, floor_abs: float = 1e-12,
                 lag: int = 10, smoothing: float = 0.5, noise_lag: int = 60,
                 noise_smoothing: float = 0.05, noise_cap: float = 0.1, vote_smoothing: float = 0.7,
                 threshold: float = 0.9, release: float = 0.2, warmup: int = 10):
        _check(epsilon >= 0, "epsilon must be >= 0")
        _check(epsilon_abs is None or epsilon_abs >= 0, "epsilon_abs must be >= 0")
        _check(noise >= 0 and floor >= 0 and floor_abs >= 0, "noise and floors must be >= 0")
        _check(isinstance(lag, int) and lag >= 1, "lag must be an integer >= 1")
        _check(isinstance(noise_lag, int) and noise_lag >= lag, "noise_lag must be an integer >= lag")
        _check(0 < smoothing <= 1 and 0 < noise_smoothing <= 1, "smoothings must be in (0, 1]")
        _check(noise_cap > 0, "noise_cap must be > 0")
        _check(0 <= vote_smoothing < 1, "vote_smoothing must be in [0, 1)")
        _check(0 < release <= threshold <= 1, "need 0 < release <= threshold <= 1")
        _check(isinstance(warmup, int) and warmup >= 0, "warmup must be an integer >= 0")
        self.epsilon, self.epsilon_abs, self.noise = epsilon, epsilon_abs, noise
        self.floor, self.floor_abs = floor, floor_abs
        self.lag, self.smoothing, self.noise_lag = lag, smoothing, noise_lag
        self.noise_smoothing, self.noise_cap = noise_smoothing, noise_cap
        self.vote_smoothing, self.threshold, self.release = vote_smoothing, threshold, release
        self.warmup = warmup
        self._window = [0.0] * (noise_lag + 1)
        self._dt = 0.01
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

    scale = math.inf  # the cap on phi_ref (an attribute a controller may set; none by default)

    @property
    def dphi(self) -> float:
        """The smoothed estimate of dphi/dt (phi units per second); 0 before two samples."""
        return self._dphi

    @property
    def converged(self) -> bool:
        return self._converged

    def update(self, phi: float | None, dt: float) -> None:
        """One control tick: phi now (``None``: the reference is undefined), dt seconds."""
        if phi is None or not math.isfinite(phi):
            self.reset()
            return
        self._dt = dt
        w = self._window
        n = self._n
        w[n % len(w)] = phi
        n = self._n = n + 1
        if phi > self.phi_ref:  # min(max(phi_ref, phi), scale), no call (phi is finite here)
            self.phi_ref = phi if phi < self.scale else self.scale
        if n > 1:  # _rate(lag), inline (this runs every tick of every running controller)
            k = n - 1 if n - 1 < self.lag else self.lag
            raw = (phi - w[(n - 1 - k) % len(w)]) / (k * dt)
            self._dphi = raw if n == 2 else self._dphi + self.smoothing * (raw - self._dphi)
        if n > 2:
            # second differences: white noise shows in them, a smooth trend hardly does
            d2 = phi - 2.0 * self._last + self._last2
            cap = self.noise_cap * self.scale or math.inf  # (no size of its own: no cap)
            d2sq = d2 * d2 if -cap < d2 < cap else cap * cap
            a = self.noise_smoothing
            self._d2sq = d2sq if n == 3 else self._d2sq + a * (d2sq - self._d2sq)
        self._last2, self._last = self._last, phi
        self._vote_on(self._votes(phi))

    def _rate(self, lag: int) -> float:
        """(phi now - phi ``k`` ticks ago) / (k dt), k = min(lag, samples - 1)."""
        k = min(self._n - 1, lag)
        w = self._window
        return (w[(self._n - 1) % len(w)] - w[(self._n - 1 - k) % len(w)]) / (k * self._dt)

    def _votes(self, phi: float) -> bool:
        if phi <= self.floor_abs or phi <= self.floor * self.phi_ref:
            return True
        if self._n < 2:
            return False
        if self.epsilon_abs is not None:
            return abs(self._dphi) <= self.epsilon_abs
        return abs(self._dphi) <= self.epsilon * self.phi_ref or self._within_noise()

    def _within_noise(self) -> bool:
        """Has phi moved no more than its noise, over the short and the long window?
        White noise of std s on phi: rms(d2) = sqrt(6) s, and a k-tick rate has std
        sqrt(2) s / (k dt); the EMA of independent short windows shrinks it by sqrt(a/(2-a))."""
        if self._n <= self.noise_lag or self.noise == 0.0:
            return False
        s = math.sqrt(self._d2sq / 6.0)
        a = self.smoothing
        short = math.sqrt(2.0 * a / (2.0 - a)) * s / (self.lag * self._dt)
        long = math.sqrt(2.0) * s / (self.noise_lag * self._dt)
        return (abs(self._dphi) <= self.noise * short
                and abs(self._rate(self.noise_lag)) <= self.noise * long)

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
