"""Distributions of the sampled conditions, and the per-run seed stream.

Run ``i`` of a study with seed ``s`` draws from its own generator

.. math:: \\text{rng}_i = \\text{PCG64}(\\text{SeedSequence}(s, \\text{spawn\\_key}=(i,)))

(the i-th child of ``SeedSequence(s).spawn``), so a draw depends only on (s, i): it is the
same serially, on any worker, in any order, and when a study is extended with more draws.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .errors import StudySpecError

#: Distribution kinds of a ``[[conditions]]`` entry.
DISTRIBUTIONS: tuple[str, ...] = ("normal", "uniform")


def run_rng(seed: int, draw: int) -> np.random.Generator:
    """The generator of draw ``draw`` of a study seeded with ``seed`` (see the module docstring)."""
    return np.random.default_rng(np.random.SeedSequence(int(seed), spawn_key=(int(draw),)))


@dataclass(frozen=True)
class Uniform:
    """x ~ U[low, high]."""

    low: float
    high: float

    def sample(self, rng: np.random.Generator) -> float:
        return float(rng.uniform(self.low, self.high))

    def support(self) -> tuple[float, float]:
        """The interval that holds every sample."""
        return (self.low, self.high)

    def to_dict(self) -> dict:
        return {"distribution": "uniform", "low": self.low, "high": self.high}


@dataclass(frozen=True)
class Normal:
    """x ~ N(mean, std²)."""

    mean: float
    std: float

    def sample(self, rng: np.random.Generator) -> float:
        return float(rng.normal(self.mean, self.std))

    def support(self) -> tuple[float, float]:
        """mean ± 4 std: where the samples lie but for a 6e-5 fraction."""
        return (self.mean - 4.0 * self.std, self.mean + 4.0 * self.std)

    def to_dict(self) -> dict:
        return {"distribution": "normal", "mean": self.mean, "std": self.std}


def _number(entry: dict, key: str, where: str) -> float:
    if key not in entry:
        raise StudySpecError(
            f"{where}.{key}", None, f"a number (the '{entry.get('distribution')}' distribution needs it)"
        )
    val = entry[key]
    if isinstance(val, bool) or not isinstance(val, int | float) or not np.isfinite(val):
        raise StudySpecError(f"{where}.{key}", val, "a finite number")
    return float(val)


def distribution_from_dict(entry: dict, where: str) -> Uniform | Normal:
    """A distribution from ``{"distribution": "uniform", "low": .., "high": ..}`` or ``"normal"``, mean, std."""
    kind = entry.get("distribution", "uniform")
    if kind not in DISTRIBUTIONS:
        raise StudySpecError(f"{where}.distribution", kind, DISTRIBUTIONS)
    if kind == "uniform":
        low, high = _number(entry, "low", where), _number(entry, "high", where)
        if high < low:
            raise StudySpecError(f"{where}.high", high, f"high ≥ low = {low}")
        return Uniform(low, high)
    mean, std = _number(entry, "mean", where), _number(entry, "std", where)
    if std < 0:
        raise StudySpecError(f"{where}.std", std, "a standard deviation ≥ 0")
    return Normal(mean, std)


__all__ = ["DISTRIBUTIONS", "Normal", "Uniform", "distribution_from_dict", "run_rng"]
