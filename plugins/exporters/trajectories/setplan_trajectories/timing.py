"""Time scaling of a planned joint path: every waypoint reached at rest, trapezoidal velocity
profiles between waypoints, all joints synchronized along each straight joint-space piece.

Why rest at every waypoint: the geometric level checked the straight joint-space pieces
between its waypoints for collisions, so the executed path must be exactly that polyline. A
polyline followed at speed through its corners has a velocity jump (an unbounded
acceleration) at every corner; stopping there keeps every joint within its velocity and
acceleration limits with no deviation from the checked path. Each piece moves all joints
proportionally (one path parameter s in [0, 1]), so they start and stop together.
"""
from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

MARGIN = 1.0 - 1e-6     # limits are met with this margin, so that rounding never crosses them
STILL = 1e-9            # [rad] a piece shorter than this in every joint is no motion


@dataclass(frozen=True)
class Sample:
    """One point of a timed trajectory (seconds from the segment's start)."""

    t: float
    q: np.ndarray
    dq: np.ndarray
    ddq: np.ndarray


@dataclass(frozen=True)
class Trapezoid:
    """Rest-to-rest profile of s from 0 to 1: accelerate at `a` for `ta`, cruise at `v` for
    `tc`, decelerate for `ta` (a triangle where tc is 0)."""

    a: float
    v: float
    ta: float
    tc: float

    @staticmethod
    def fit(v_max: float, a_max: float) -> Trapezoid:
        """The fastest profile over unit distance with |ds/dt| <= v_max, |d2s/dt2| <= a_max."""
        if v_max * v_max / a_max >= 1.0:            # never reaches v_max: a triangle
            ta = float(np.sqrt(1.0 / a_max))
            return Trapezoid(a_max, a_max * ta, ta, 0.0)
        ta = v_max / a_max
        return Trapezoid(a_max, v_max, ta, (1.0 - v_max * ta) / v_max)

    @property
    def duration(self) -> float:
        return 2 * self.ta + self.tc

    def breaks(self) -> tuple[float, ...]:
        """The times where the acceleration changes."""
        return (0.0, self.ta, self.ta + self.tc, self.duration)

    def at(self, t: float) -> tuple[float, float, float]:
        """(s, ds/dt, d2s/dt2) at time t; at a break, the acceleration of the phase that begins."""
        a, v, ta, tc, T = self.a, self.v, self.ta, self.tc, self.duration
        if t >= T:
            return 1.0, 0.0, 0.0
        if t < ta:
            return 0.5 * a * t * t, a * t, a
        s_a = 0.5 * a * ta * ta
        if t < ta + tc:
            return s_a + v * (t - ta), v, 0.0
        r = T - t
        return 1.0 - 0.5 * a * r * r, a * r, -a


def piece_profile(d: np.ndarray, v_lim: np.ndarray, a_lim: np.ndarray) -> Trapezoid:
    """The profile of one straight piece q0 + s d: the path speed and acceleration that keep
    every joint within its limits (the joint with the tightest ratio decides)."""
    moving = np.abs(d) > STILL
    v = float(np.min(v_lim[moving] / np.abs(d[moving]))) * MARGIN
    a = float(np.min(a_lim[moving] / np.abs(d[moving]))) * MARGIN
    return Trapezoid.fit(v, a)


def time_path(way: Sequence[Sequence[float]], v_lim: Sequence[float], a_lim: Sequence[float],
              dt: float) -> list[Sample]:
    """Samples of the polyline `way` (K x dof) timed piece by piece: every `dt` seconds and at
    every break of a profile (so that a controller interpolating between points reproduces
    it), the waypoints at rest. Repeated waypoints are skipped; one waypoint is one sample."""
    w = np.atleast_2d(np.asarray(way, float))
    v_lim, a_lim = np.asarray(v_lim, float), np.asarray(a_lim, float)
    zero = np.zeros(w.shape[1])
    out = [Sample(0.0, w[0].copy(), zero, zero)]
    t0 = 0.0
    for k in range(len(w) - 1):
        d = w[k + 1] - w[k]
        if np.all(np.abs(d) <= STILL):
            continue
        prof = piece_profile(d, v_lim, a_lim)
        T = prof.duration
        last = out[-1]                  # the piece starts at rest, with this piece's acceleration
        out[-1] = Sample(last.t, last.q, last.dq, prof.at(0.0)[2] * d)
        for t in _times(prof, dt):
            s, ds, dds = prof.at(t)
            q = w[k + 1].copy() if t >= T else w[k] + s * d
            out.append(Sample(t0 + t, q, ds * d, dds * d))
        t0 += T
    return out


def _times(prof: Trapezoid, dt: float) -> list[float]:
    """The sample times of one piece after its start: the profile's breaks and a `dt` grid,
    less grid points that would crowd a break (times stay strictly increasing when rounded)."""
    breaks = [b for b in prof.breaks()[1:] if b > 0.0]
    grid = [t for t in np.arange(dt, prof.duration, dt).tolist()
            if min(abs(t - b) for b in breaks) > 0.05 * dt]
    return sorted({*breaks, *grid})
