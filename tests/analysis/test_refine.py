"""Safeguarded Newton refinement of bracketed roots: accuracy against analytic roots, and the
stop at the rounding floor (no bisection of an already resolved bracket)."""

from __future__ import annotations

import numpy as np

from rocketlin.analysis._refine import refine_roots


def _counted(fun):
    calls = []

    def f(x):
        calls.append(x.size)
        return fun(x)

    return f, calls


def test_analytic_roots_to_the_tolerance():
    # x² = c: roots √c; sin x = 1/2 on [0, 1]: π/6; (x − 1)³ (a triple root: Newton is linear)
    c = np.array([2.0, 300.0, 1e-6, 1e6])  # disjoint brackets
    a, b = np.sqrt(c) * 0.5, np.sqrt(c) * 1.7
    fun = lambda x, c=c: (x * x - c[_idx(x, a, b)], 2 * x)  # noqa: E731
    roots, ok = refine_roots(fun, a, b, a * a - c, b * b - c)
    assert ok.all()
    assert np.max(np.abs(roots - np.sqrt(c)) / np.sqrt(c)) <= 2e-13
    r, ok = refine_roots(lambda x: (np.sin(x) - 0.5, np.cos(x)), np.array([0.0]), np.array([1.0]),
                         np.array([-0.5]), np.array([np.sin(1.0) - 0.5]))  # fmt: skip
    assert ok.all() and abs(r[0] - np.pi / 6) <= 1e-13 * np.pi / 6
    r, ok = refine_roots(lambda x: ((x - 1.0) ** 3, 3 * (x - 1.0) ** 2), np.array([0.3]),
                         np.array([2.0]), np.array([-(0.7**3)]), np.array([1.0]))  # fmt: skip
    assert ok.all() and abs(r[0] - 1.0) <= 1e-12


def _idx(x, a, b):
    """Which bracket each active point belongs to (the brackets here are disjoint)."""
    return np.array([int(np.flatnonzero((a <= v) & (v <= b))[0]) for v in x])


def test_stops_at_the_rounding_floor():
    """A root whose function value is only known to rounding (here ±1e-16 noise): Newton
    resolves it in a few steps; the bracket is not bisected down to the tolerance after that."""
    rng = np.random.default_rng(0)

    def noisy(x):
        return np.tanh(x - 0.3) + 1e-16 * rng.standard_normal(x.size), 1 / np.cosh(x - 0.3) ** 2

    fun, calls = _counted(noisy)
    r, ok = refine_roots(fun, np.array([0.0]), np.array([1.0]), np.array([np.tanh(-0.3)]),
                         np.array([np.tanh(0.7)]))  # fmt: skip
    assert ok.all() and abs(r[0] - 0.3) <= 1e-13
    assert len(calls) <= 8  # quadratic convergence from the secant start
