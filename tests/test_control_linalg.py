"""Properties of the damped pseudo-inverse and the nullspace projector."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from cbl.control.linalg import damped_pinv, inverse_singular_values, nullspace, row_pinv

DAMPING = 1e-3


@st.composite
def matrices(draw, min_sv: float = 0.05, max_rows: int = 4, max_cols: int = 7):
    """An m x n matrix (m <= n) with every singular value in [min_sv, 10]: away from
    singularities."""
    n = draw(st.integers(1, max_cols))
    m = draw(st.integers(1, min(max_rows, n)))
    seed = draw(st.integers(0, 2**32 - 1))
    rng = np.random.default_rng(seed)
    U, _ = np.linalg.qr(rng.normal(size=(m, m)))
    V, _ = np.linalg.qr(rng.normal(size=(n, n)))
    s = rng.uniform(min_sv, 10.0, m)
    return (U * s) @ V[:m]


@settings(deadline=None)
@given(matrices())
def test_pseudo_inverse_identities_away_from_singularities(J):
    P = damped_pinv(J, DAMPING)
    assert np.allclose(J @ P @ J, J, atol=1e-9)
    assert np.allclose(P @ J @ P, P, atol=1e-9)
    assert np.allclose(P, np.linalg.pinv(J), atol=1e-9)


@settings(deadline=None)
@given(matrices())
def test_nullspace_is_an_orthogonal_projector_that_J_cannot_see(J):
    N = nullspace(J, damped_pinv(J, DAMPING))
    assert np.allclose(J @ N, 0.0, atol=1e-9)
    assert np.allclose(N @ N, N, atol=1e-9)
    assert np.allclose(N, N.T, atol=1e-9)
    assert np.isclose(np.trace(N), J.shape[1] - J.shape[0], atol=1e-8)


@settings(deadline=None)
@given(st.integers(1, 9), st.integers(0, 2**32 - 1))
def test_row_fast_path_matches_the_svd_scheme(n, seed):
    rng = np.random.default_rng(seed)
    g = rng.normal(size=n) * 10.0 ** rng.uniform(-6, 2)
    damping = 10.0 ** rng.uniform(-4, 0)
    U, s, Vt = np.linalg.svd(g[None, :], full_matrices=False)
    slow = (Vt.T * inverse_singular_values(s, damping)) @ U.T
    assert np.allclose(damped_pinv(g[None, :], damping), slow, rtol=1e-9, atol=1e-300)
    assert np.allclose(row_pinv(g, damping), slow[:, 0], rtol=1e-9, atol=1e-300)


@settings(max_examples=50, deadline=None)
@given(matrices(min_sv=1e-12), st.floats(1e-4, 1.0))
def test_damped_pinv_is_bounded_and_finite_near_singularities(J, damping):
    P = damped_pinv(J, damping)
    assert np.all(np.isfinite(P))
    assert np.linalg.norm(P, 2) <= 1.0 / damping * (1 + 1e-9)
    N = nullspace(J, P)
    assert np.all(np.isfinite(N))
    eig = np.linalg.eigvalsh((N + N.T) / 2)
    assert eig.min() >= -1e-9 and eig.max() <= 1 + 1e-9


def test_damping_is_continuous_at_the_threshold():
    s = np.array([1e-3 * (1 - 1e-9), 1e-3, 1e-3 * (1 + 1e-9)])
    inv = inverse_singular_values(s, 1e-3)
    assert np.allclose(inv, 1e3, rtol=1e-6)
    assert inverse_singular_values(np.array([0.0]), 1e-3)[0] == 0.0


def test_exact_zero_rank_stays_zero():
    assert np.array_equal(damped_pinv(np.zeros((2, 3)), 0.0), np.zeros((3, 2)))
    assert np.array_equal(row_pinv(np.zeros(4), 0.0), np.zeros(4))


def test_a_singular_direction_is_damped_not_inverted():
    J = np.diag([1.0, 1e-9])
    P = damped_pinv(J, 1e-3)
    assert np.isclose(P[0, 0], 1.0)
    assert abs(P[1, 1]) <= 1e-3  # s / damping^2 = 1e-9 / 1e-6


def test_bad_arguments_are_refused():
    with pytest.raises(ValueError):
        damped_pinv(np.eye(2), -1.0)
    with pytest.raises(ValueError):
        damped_pinv(np.zeros(3))
