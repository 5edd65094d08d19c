"""Potential kinds: phi and its gradient J = dphi/dtau from an error and its Jacobian.

``quadratic``: phi = 1/2 e^T e, J = e^T de/dtau (1 x n, the paper's gradient). Its one
parameter is ``reference`` (LANGUAGE.md s.3; see :mod:`cbl.control.reference`).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Mapping

import numpy as np

from cbl.control.reference import (
    FixedReference,
    NamedReference,
    OwnQuantity,
    Reference,
    SampledReference,
)
from cbl.control.sampled import SampleMemory
from cbl.errors import CblRuntimeError, did_you_mean
from cbl.lang.checked import ParamValue, PotentialDef

if TYPE_CHECKING:
    from cbl.runtime.plant import Plant

KINDS: Mapping[str, tuple[str, ...]] = {"quadratic": ("reference",)}  # kind -> its parameters
SAMPLED = "sampled"


class Quadratic:
    """phi = 1/2 e^T e over the error of a reference."""

    def __init__(self, reference: Reference):
        self.reference = reference
        self._shape: tuple[int, ...] = ()
        self.scale = math.inf  # phi with the signal at zero, for a fixed reference (known once evaluated)

    def evaluate(self, grad: np.ndarray) -> float | None:
        """phi now, with J written into ``grad`` (n,); ``None`` when the reference is undefined."""
        got = self.reference.error()
        if got is None:
            return None
        e, A = got
        if A.shape != self._shape:
            _check_jacobian(e, A, grad)
            self._shape = A.shape
            if isinstance(self.reference, FixedReference):
                r = np.broadcast_to(self.reference.value, e.shape)
                self.scale = 0.5 * float(r.dot(r)) or math.inf  # r = 0: no size to judge by
        e.dot(A, out=grad)  # the BLAS product of np.matmul, without its ufunc dispatch
        return 0.5 * float(e.dot(e))


def make_potential(defn: PotentialDef, plant: "Plant", sensor: str, effector: str,
                   memory: SampleMemory | None, rng: np.random.Generator) -> Quadratic:
    """The potential ``defn`` on one (sensor, effector) pair of ``plant``."""
    if defn.kind not in KINDS:
        raise CblRuntimeError(f"potential '{defn.name}': unknown kind '{defn.kind}'"
                              f"{did_you_mean(defn.kind, list(KINDS))}", defn.span)
    for k in defn.params:
        if k not in KINDS[defn.kind]:
            raise CblRuntimeError(f"potential '{defn.name}': {defn.kind} takes no parameter "
                                  f"'{k}'{did_you_mean(k, list(KINDS[defn.kind]))}", defn.span)
    ref = make_reference(defn.params.get("reference"), plant, sensor, effector, memory, rng)
    return Quadratic(ref)


def make_reference(value: ParamValue | None, plant: "Plant", sensor: str, effector: str,
                   memory: SampleMemory | None, rng: np.random.Generator) -> Reference:
    if value is None:
        return OwnQuantity(plant, sensor, effector)
    if isinstance(value, str):
        if value == SAMPLED:
            mem = memory if memory is not None else SampleMemory(plant.robot.name, effector)
            return SampledReference(plant, sensor, effector, mem, rng)
        return NamedReference(plant, sensor, effector, value)
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        return FixedReference(plant, sensor, effector, float(value))
    if (isinstance(value, tuple) and value
            and all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in value)):
        return FixedReference(plant, sensor, effector, tuple(float(x) for x in value))
    raise CblRuntimeError(f"reference {value!r}: expected a number, a vector of numbers, "
                          "center or sampled")


def _check_jacobian(e: np.ndarray, A: np.ndarray, grad: np.ndarray) -> None:
    if A.ndim != 2 or A.shape != (e.size, grad.size):
        raise CblRuntimeError(f"the plant gave a Jacobian of shape {A.shape}; expected "
                              f"({e.size}, {grad.size}): error values x motor variables")
