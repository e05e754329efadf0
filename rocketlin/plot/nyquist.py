"""Nyquist plot of an open loop, with the far field compressed, and the closed-loop pole map.

**Nyquist.** L(jω) for ω > 0 (solid) and its mirror image for ω < 0 (dashed), the critical
point −1 and the unit circle. Launch-vehicle loops reach |L| ≫ 1 at low frequency (aero
instability, integrators), which would shrink the region around −1 to a dot; points with
|L| > R are therefore drawn at radius R·(2 − R/|L|) (continuous with slope 1 at R; |L| → ∞ maps
to 2R), the two circles R and 2R dashed. The compression keeps the angle, so encirclements of
−1 (which lies inside R) are unchanged.

**Pole map.** Closed-loop poles as damping ratio ζ = −Re(s)/|s| against natural frequency |s|
(log scale), the usual view for lightly damped flexible vehicles: unstable poles (ζ < 0) in red;
ζ on a symmetric-log axis (linear within ±0.001) so that ζ = 0.005 stands clear of 0.
For a discrete loop the z-plane poles are mapped by s = ln(z)/Δt first.
"""

from __future__ import annotations

import numpy as np

from ..errors import AnalysisError
from ._mpl import FAIL_COLOUR, PASS_COLOUR, ZONE_COLOUR, axes_or_new, colour_cycle, plain_log_ticks
from .response import FrequencyResponse

__all__ = ["nyquist_plot", "pole_map_plot", "compress_radius"]


def compress_radius(values: np.ndarray, radius: float) -> np.ndarray:
    """Map complex points with |L| > R to radius R·(2 − R/|L|), keeping the angle.

    Parameters
    ----------
    values : ndarray of complex
        Points of L(jω), any shape (dimensionless).
    radius : float
        R, the radius (dimensionless, |L|) beyond which points are compressed; > 0.

    Returns
    -------
    ndarray of complex
        Same shape; every point within 2R.
    """
    v = np.asarray(values, dtype=complex)
    if not radius > 0:
        raise AnalysisError(f"compression radius must be > 0; got {radius}")
    r = np.abs(v)
    out = v.copy()
    far = r > radius
    out[far] = v[far] / r[far] * radius * (2.0 - radius / r[far])
    return out


def nyquist_plot(
    response: FrequencyResponse,
    report=None,
    *,
    ax=None,
    radius: float = 3.0,
    mirror: bool = True,
    colour: str | None = None,
) -> dict:
    """Draw the Nyquist plot of one loop.

    Parameters
    ----------
    response : FrequencyResponse
        The sampled loop.
    report : MarginReport, optional
        Marks its crossings.
    ax : Axes, optional
        Matplotlib axes to draw in (default a new figure).
    radius : float
        R, the radius (dimensionless, |L|) beyond which |L| is compressed (module
        docstring).
    mirror : bool
        Also draw ω < 0.
    colour : str, optional
        Matplotlib colour of the curve.

    Returns
    -------
    dict
        ``curve``, ``mirror`` (Line2D or None), ``critical``, ``circles``, ``crossings``.
    """
    ax = axes_or_new(ax, figsize=(6.0, 6.0))
    colour = colour or colour_cycle(0)
    z = compress_radius(response.values, radius)
    (line,) = ax.plot(z.real, z.imag, color=colour, lw=1.2, label=response.label or None)
    mline = None
    if mirror:
        (mline,) = ax.plot(z.real, -z.imag, color=colour, lw=0.8, ls="--", alpha=0.6)
    t = np.linspace(0.0, 2 * np.pi, 361)
    circles = [ax.plot(np.cos(t), np.sin(t), color="0.5", lw=0.6, ls=":")[0]]
    for r in (radius, 2.0 * radius):
        circles.append(ax.plot(r * np.cos(t), r * np.sin(t), color="0.7", lw=0.6, ls="--")[0])
    (crit,) = ax.plot(-1.0, 0.0, "+", ms=12, mew=2, color=ZONE_COLOUR)
    out: dict = {
        "curve": line,
        "mirror": mline,
        "critical": crit,
        "circles": circles,
        "crossings": [],
    }
    if report is not None:
        for c in report.crossings.all:
            if c.frequency <= 0:
                continue
            mag = 10.0 ** (c.magnitude_db / 20.0)
            v = compress_radius(np.array([mag * np.exp(1j * np.radians(c.phase_deg))]), radius)[0]
            (mk,) = ax.plot(v.real, v.imag, "o" if c.kind == "gain" else "s", ms=4, mfc="white",
                            mec=colour, zorder=5)  # fmt: skip
            out["crossings"].append(mk)
    lim = 2.1 * radius
    ax.set_xlim(-lim, lim)
    ax.set_ylim(-lim, lim)
    ax.set_aspect("equal")
    ax.axhline(0.0, color="0.8", lw=0.5)
    ax.axvline(0.0, color="0.8", lw=0.5)
    ax.set_xlabel("Re L")
    ax.set_ylabel("Im L")
    ax.text(0.02, 0.02, f"|L| > {radius:g} compressed: radius {radius:g}(2 − {radius:g}/|L|)",
            transform=ax.transAxes, fontsize=7, color="0.4")  # fmt: skip
    return out


def pole_map_plot(poles, *, ax=None, dt: float | None = None, colour: str | None = None) -> dict:
    """Closed-loop poles as damping ratio against natural frequency.

    Parameters
    ----------
    poles : array_like of complex, or MarginReport / StabilityCertificate
        Poles in rad/s (z-plane with ``dt``); a report supplies its certificate's
        ``closed_loop_poles``.
    ax : Axes, optional
    dt : float, optional
        Sample time, s, for z-plane poles.
    colour : str, optional
        Colour of the stable poles.

    Returns
    -------
    dict
        ``stable``, ``unstable`` (Line2D), ``zero_line``.
    """
    if hasattr(poles, "certificate"):
        poles = poles.certificate.closed_loop_poles
    elif hasattr(poles, "closed_loop_poles"):
        poles = poles.closed_loop_poles
    p = np.asarray(poles, dtype=complex).ravel()
    if dt is not None:
        p = np.log(p[p != 0]) / dt
    p = p[p.imag >= 0]
    wn = np.abs(p)
    keep = wn > 0
    wn, zeta = wn[keep], -p.real[keep] / wn[keep]
    ax = axes_or_new(ax, figsize=(6.0, 4.0))
    bad = zeta <= 0
    (st,) = ax.semilogx(
        wn[~bad], zeta[~bad], "o", ms=4, color=colour or PASS_COLOUR, label="stable"
    )
    (un,) = ax.semilogx(wn[bad], zeta[bad], "x", ms=7, mew=2, color=FAIL_COLOUR, label="unstable")
    from matplotlib.ticker import NullLocator

    zl = ax.axhline(0.0, color=FAIL_COLOUR, lw=0.8, alpha=0.7)
    ax.set_yscale("symlog", linthresh=1e-3, linscale=0.5)
    ax.set_ylim(min(-1e-2, 2.0 * float(zeta.min(initial=0.0))), 1.2)
    ax.grid(True, which="major", lw=0.3, alpha=0.6)
    plain_log_ticks(ax.xaxis)
    ax.yaxis.set_minor_locator(NullLocator())
    ax.set_xlabel("natural frequency |s| [rad/s]")
    ax.set_ylabel("damping ratio ζ")
    if bad.any():
        ax.legend(loc="upper left", fontsize=8)
    return {"stable": st, "unstable": un, "zero_line": zl}


def transmission_zeros(system) -> np.ndarray:
    """Finite zeros of a SISO state-space system (rad/s): the finite generalised eigenvalues
    of the Rosenbrock pencil ([A B; C D], [I 0; 0 0])."""
    import scipy.linalg

    a, b, c, d = (np.asarray(m, dtype=float) for m in (system.A, system.B, system.C, system.D))
    n = a.shape[0]
    if n == 0:
        return np.zeros(0, complex)
    m = np.block([[a, b], [c, d]])
    e = np.zeros_like(m)
    e[:n, :n] = np.eye(n)
    alpha, beta = scipy.linalg.eigvals(m, e, homogeneous_eigvals=True)
    finite = np.abs(beta) > 1e-9 * np.maximum(np.abs(alpha), 1.0)
    return alpha[finite] / beta[finite]


def s_plane_plot(
    open_loop_poles, open_loop_zeros, closed_loop_poles, *, ax=None, linthresh: float = 0.1
) -> dict:
    """s-plane map: open-loop poles (×), zeros (○) and closed-loop poles (■), in rad/s.

    Both axes are symmetric-logarithmic (linear within ±``linthresh`` rad/s), so the drift poles
    near the origin and the bending poles at hundreds of rad/s are both readable; the right half
    plane is shaded.

    Parameters
    ----------
    open_loop_poles, open_loop_zeros, closed_loop_poles : array_like of complex
        rad/s.
    ax : Axes, optional
    linthresh : float
        Half-width of the linear part of both axes, rad/s.

    Returns
    -------
    dict
        ``open_poles``, ``zeros``, ``closed_poles`` (Line2D).
    """
    ax = axes_or_new(ax, figsize=(6.0, 5.0))
    out = {}
    for key, pts, style in (
        ("closed_poles", closed_loop_poles, {"marker": "s", "ms": 4, "color": "#c62828", "mfc": "#c62828"}),
        ("open_poles", open_loop_poles, {"marker": "x", "ms": 6, "mew": 1.3, "color": "#1565c0"}),
        ("zeros", open_loop_zeros, {"marker": "o", "ms": 6, "mfc": "none", "mew": 1.1, "color": "#2e7d32"}),
    ):  # fmt: skip
        p = np.asarray(pts, dtype=complex).ravel()
        (out[key],) = ax.plot(p.real, p.imag, ls="none", zorder=4, **style)
    out["closed_poles"].set_label("closed-loop poles")
    out["open_poles"].set_label("open-loop poles")
    out["zeros"].set_label("open-loop zeros")
    ax.set_xscale("symlog", linthresh=linthresh)
    ax.set_yscale("symlog", linthresh=linthresh)
    for axis in (ax.xaxis, ax.yaxis):
        _power_ticks(axis, linthresh)
    ax.axvspan(0.0, max(ax.get_xlim()[1], 1.0), color="#ffcdd2", alpha=0.35, zorder=0)
    ax.axhline(0.0, color="0.5", lw=0.6)
    ax.axvline(0.0, color="0.5", lw=0.6)
    ax.set_xlabel("Re s [rad/s] (symlog)")
    ax.set_ylabel("Im s [rad/s] (symlog)")
    ax.grid(True, lw=0.3, alpha=0.6)
    ax.legend(fontsize=7, loc="upper left")
    return out


_SUPERSCRIPT = str.maketrans("0123456789-", "⁰¹²³⁴⁵⁶⁷⁸⁹⁻")


def _power_label(x: float, _pos=None) -> str:
    """±10ⁿ as plain text (no mathtext: it is a large share of a report's drawing time)."""
    if x == 0:
        return "0"
    e = np.log10(abs(x))
    if not np.isclose(e, round(e)):
        return ""
    return ("−" if x < 0 else "") + "10" + str(int(round(e))).translate(_SUPERSCRIPT)


def _power_ticks(axis, linthresh: float) -> None:
    """Symlog decades, at most 9 labelled, as plain-text powers of ten."""
    from matplotlib.ticker import FuncFormatter, NullFormatter, NullLocator, SymmetricalLogLocator

    locator = SymmetricalLogLocator(base=10.0, linthresh=linthresh, subs=[1.0])
    locator.set_params(numticks=9)
    axis.set_major_locator(locator)
    axis.set_major_formatter(FuncFormatter(_power_label))
    axis.set_minor_formatter(NullFormatter())
    axis.set_minor_locator(NullLocator())  # no unlabelled minor Tick objects to build
