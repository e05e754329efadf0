"""Benchmark: rocketlin's margin engine against python-control on flexible pitch loops.

Loop family (pitch plane, loop broken at the actuator command, docs/theory/plant.md, docs/theory/blocks.md, docs/theory/design.md):
rigid body with aerodynamic instability θ̈ = μ_α θ + μ_c δ + slosh reactions, two spring-mass
slosh modes driven by the rigid acceleration, N bending modes (ζ = 0.005, 1 to 60 Hz, log-spaced)
driven by the gimbal force and seen by the sensor through their slopes, a second-order actuator
(60 rad/s, ζ 0.7), a PD law tuned for a 2 rad/s crossover and a second-order low-pass (30 rad/s).
The first bending mode is phase stabilised (+6 dB isolated peak); the others are gain stabilised
with isolated peaks drawn in [−45, −15] dB (a fixed seed), signs random: "realistic slopes".

For each N it times (best of ``--repeat`` runs, one BLAS thread by default for both tools):

* rocketlin: ``prepare_loop`` + response at 2000 log-spaced points; the complete analysis
  ``stability_margins`` (all crossings, certificate, delay and disk margins, classification
  against the modes, criteria verdicts), without and with an exact 20 ms delay;
* python-control 0.10.2: ``frequency_response`` at the same 2000 points, ``stability_margins``
  on the state space (polynomial route) and on an FRD of those 2000 points plus ω = 0 (failures
  caught). "pc grid" crossings are what a user gets from the 2000-point response: sign
  changes, log-linear interpolation, and a look at L(0);

and compares the crossing frequencies of each against a dense reference: the response
C (jωI − A)⁻¹ B by a unitary Schur reduction and one triangular solve per frequency (checked
against plain dense LAPACK solves at random frequencies) on a pole-aware grid of log 2000/decade
plus 1601 points in ω_n(1 ± 40ζ) around every lightly damped pole, sign-change brackets refined by
60 bisections. Phase crossovers with |L| < 1e-4 (GM > 80 dB) are ignored by every tool.

Run:  python benchmarks/margins.py [--sizes 10 25 50 100 200] [--repeat 5] [--threads 1]
"""

from __future__ import annotations

import argparse
import os
import sys


def _args():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--sizes", type=int, nargs="+", default=[10, 25, 50, 100, 200])
    p.add_argument("--repeat", type=int, default=5)
    p.add_argument("--threads", type=int, default=1, help="BLAS threads (set before numpy loads)")
    p.add_argument("--no-reference", action="store_true", help="skip the dense reference")
    return p.parse_args()


ARGS = _args() if __name__ == "__main__" else None
if ARGS is not None:
    for var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ[var] = str(ARGS.threads)

import time  # noqa: E402
import warnings  # noqa: E402

import numpy as np  # noqa: E402
import scipy.linalg as sla  # noqa: E402

from rocketlin.analysis import LoopMode, LoopModes, prepare_loop, stability_margins  # noqa: E402
from rocketlin.vehicle.model import Criteria  # noqa: E402

FLOOR = 1e-4
MU_A, MU_C = 1.2, 3.5
WC, ZC = 2.0, 0.6
KP, KD = (WC**2 + MU_A) / MU_C, 2 * ZC * WC / MU_C
WA, ZA = 60.0, 0.7
WL, ZL = 30.0, 0.6
SLOSH = [(3.6, 0.01, 1.0, 0.04), (5.0, 0.01, 1.0, 0.03)]  # ω rad/s, ζ, κ, ε
ZB = 0.005
OMEGA_2000 = np.logspace(-2, np.log10(3000.0), 2000)
OMEGA_FRD = np.concatenate([[0.0], OMEGA_2000])  # ω = 0 included, where the aero margin sits


# --------------------------------------------------------------------- loop family
def pitch_loop(n_bending: int, *, seed: int = 0):
    """(A, B, C, D) of the benchmark loop with N bending modes, and its LoopModes."""
    rng = np.random.default_rng(seed)
    wb = 2 * np.pi * np.geomspace(1.0, 60.0, n_bending)
    s = 1j * wb
    shaping = np.abs((KP + KD * s) * WA**2 / (s**2 + 2 * ZA * WA * s + WA**2)
                     * WL**2 / (s**2 + 2 * ZL * WL * s + WL**2))  # fmt: skip
    peaks = np.concatenate([[6.0], rng.uniform(-45.0, -15.0, n_bending - 1)])
    signs = rng.choice([-1.0, 1.0], n_bending)
    for _attempt in range(10):
        g = 10 ** (peaks / 20) * 2 * ZB * wb**2 / shaping * signs
        for sign in (1.0, -1.0):
            g[0] = sign * abs(g[0])
            A, B, C, D = _assemble(wb, g)
            if np.all(np.linalg.eigvals(A - B @ C).real < 0):
                return (A, B, C, D), _modes(wb)
        peaks[1:] -= 3.0
    raise RuntimeError(f"no stable loop with {n_bending} modes")


def _modes(wb):
    slosh = tuple(LoopMode(f"slosh{j + 1}", "slosh", w, z) for j, (w, z, _, _) in enumerate(SLOSH))
    bend = tuple(LoopMode(f"bend{i + 1}", "bending", float(w), ZB) for i, w in enumerate(wb))
    return LoopModes(slosh + bend, drift_frequency=0.0, band=0.05)


def _assemble(wb, g):
    ns, nb = len(SLOSH), len(wb)
    n = 2 + 2 + 2 * ns + 2 * nb + 2
    A = np.zeros((n, n))
    B = np.zeros((n, 1))
    A[0, 1], A[1, 0], A[1, 1], B[1, 0] = 1.0, -(WA**2), -2 * ZA * WA, WA**2  # actuator δ, δ̇
    th = 2
    A[th, th + 1] = 1.0
    acc = np.zeros(n)  # rigid acceleration θ̈ as a row over the states
    acc[th], acc[0] = MU_A, MU_C
    for j, (_, _, _, eps) in enumerate(SLOSH):
        acc[4 + 2 * j] = eps
    A[th + 1] = acc
    for j, (w, z, kap, _) in enumerate(SLOSH):
        k = 4 + 2 * j
        A[k, k + 1] = 1.0
        A[k + 1] = -kap * acc
        A[k + 1, k] -= w**2
        A[k + 1, k + 1] -= 2 * z * w
    y = np.zeros(n)
    y[th], y[th + 1] = KP, KD
    for i in range(nb):
        k = 4 + 2 * ns + 2 * i
        A[k, k + 1] = 1.0
        A[k + 1, k], A[k + 1, k + 1], A[k + 1, 0] = -(wb[i] ** 2), -2 * ZB * wb[i], g[i]
        y[k], y[k + 1] = KP, KD
    k = n - 2
    A[k, k + 1] = 1.0
    A[k + 1, k], A[k + 1, k + 1] = -(WL**2), -2 * ZL * WL
    A[k + 1, :k] += WL**2 * y[:k]
    C = np.zeros((1, n))
    C[0, k] = 1.0
    return A, B, C, np.zeros((1, 1))


# --------------------------------------------------------------------- dense reference
class Reference:
    """C (jωI − A)⁻¹ B by complex Schur form and triangular solves (independent of rocketlin)."""

    def __init__(self, A, B, C, D):
        self.T, Z = sla.schur(A, output="complex")
        self.bt = Z.conj().T @ B[:, 0]
        self.ct = C[0] @ Z
        self.d = float(D[0, 0])
        self.A, self.B, self.C = A, B, C

    def __call__(self, omega, batch=8192):
        omega = np.atleast_1d(omega)
        out = np.empty(omega.size, dtype=complex)
        n = self.T.shape[0]
        for lo in range(0, omega.size, batch):
            x = 1j * omega[lo : lo + batch]
            y = np.empty((x.size, n), dtype=complex)
            for i in range(n - 1, -1, -1):
                acc = self.bt[i] + (y[:, i + 1 :] @ self.T[i, i + 1 :] if i + 1 < n else 0.0)
                y[:, i] = acc / (x - self.T[i, i])
            out[lo : lo + batch] = y @ self.ct + self.d
        return out

    def check_against_dense_solves(self, rng, count=40) -> float:
        w = np.exp(rng.uniform(np.log(0.01), np.log(3000.0), count))
        n = self.A.shape[0]
        dense = np.array([self.C[0] @ np.linalg.solve(1j * wk * np.eye(n) - self.A, self.B[:, 0])
                          for wk in w]) + self.d  # fmt: skip
        return float(np.max(np.abs(self(w) - dense) / np.abs(dense)))


def reference_grid(A):
    lam = np.linalg.eigvals(A)
    lam = lam[lam.imag > 0]
    z = -lam.real / np.abs(lam)
    light = lam[z < 0.3]
    zl = np.maximum(z[z < 0.3], 1e-9)
    k = np.linspace(-40, 40, 1601)
    pts = (np.abs(light)[:, None] * (1 + k[None, :] * zl[:, None])).ravel()
    logg = np.logspace(-3, np.log10(3e4), int(7.5 * 2000))
    w = np.unique(np.concatenate([logg, pts, light.imag]))
    return w[w > 0]


def reference_crossings(ref: Reference, grid):
    lw = ref(grid)
    gains = _bisect(ref, grid, np.abs(lw) - 1.0, lambda v: np.abs(v) - 1.0)
    ph = _bisect(ref, grid, lw.imag, lambda v: v.imag)
    if ph.size:
        v = ref(ph)
        ph = ph[(v.real < 0) & (np.abs(v) >= FLOOR)]
    l0 = ref(np.array([0.0]))[0].real
    if l0 < 0 and abs(l0) >= FLOOR:
        ph = np.concatenate([[0.0], ph])
    return gains, ph


def _bisect(ref, grid, f, fun, iters=60):
    idx = np.flatnonzero(np.sign(f[:-1]) * np.sign(f[1:]) < 0)
    a, b = grid[idx].copy(), grid[idx + 1].copy()
    fa = f[idx].copy()
    for _ in range(iters):
        m = 0.5 * (a + b)
        fm = fun(ref(m))
        left = np.sign(fm) == np.sign(fa)
        a, fa = np.where(left, m, a), np.where(left, fm, fa)
        b = np.where(left, b, m)
    return 0.5 * (a + b)


# --------------------------------------------------------------------- comparisons
def grid_crossings(omega, lw, l0):
    """Crossings a user gets from a sampled response: sign changes, interpolated in log ω, plus
    an explicit look at L(0) (the aero gain margin of an aero-unstable loop sits at ω = 0)."""

    def interp(f):
        idx = np.flatnonzero(np.sign(f[:-1]) * np.sign(f[1:]) < 0)
        t = f[idx] / (f[idx] - f[idx + 1])
        return np.exp(np.log(omega[idx]) + t * (np.log(omega[idx + 1]) - np.log(omega[idx])))

    gains = interp(np.abs(lw) - 1.0)
    ph_all = interp(lw.imag)
    keep = np.interp(ph_all, omega, lw.real) < 0
    keep &= np.interp(ph_all, omega, np.abs(lw)) >= FLOOR
    ph = ph_all[keep]
    if l0.real < 0 and abs(l0) >= FLOOR:
        ph = np.concatenate([[0.0], ph])
    return gains, ph


def match(ref, got, rtol=1e-2):
    """(missed, spurious, max relative error of matched) with one-to-one nearest matching."""
    ref, got = np.sort(np.asarray(ref, float)), list(np.sort(np.asarray(got, float)))
    errs, missed = [], 0
    for r in ref:
        if not got:
            missed += 1
            continue
        j = int(np.argmin([abs(g - r) for g in got]))
        if abs(got[j] - r) <= rtol * max(r, 1e-12) or (r == 0 and got[j] == 0):
            errs.append(0.0 if r == 0 else abs(got[j] - r) / r)
            got.pop(j)
        else:
            missed += 1
    return missed, len(got), (max(errs) if errs else 0.0)


def best_of(fun, repeat):
    """(best wall time, best CPU time of this process, last result); CPU time is what a loaded
    machine does not inflate by the other processes' share of the cores."""
    walls, cpus, out = [], [], None
    for _ in range(repeat):
        t, c = time.perf_counter(), time.process_time()
        out = fun()
        cpus.append(time.process_time() - c)
        walls.append(time.perf_counter() - t)
    return (min(walls), min(cpus)), out


def python_control_margins(sys, *, frd=False):
    import control

    t = time.perf_counter()
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            target = control.frd(sys, OMEGA_FRD) if frd else sys
            _, _, _, wpc, wgc, _ = control.stability_margins(target, returnall=True)
    except Exception as exc:  # noqa: BLE001  (report python-control's failure as it is)
        return time.perf_counter() - t, None, f"{type(exc).__name__}"
    return time.perf_counter() - t, (np.asarray(wgc, float), np.asarray(wpc, float)), ""


def fmt_acc(m):
    return "—" if m is None else f"{m[0]}/{m[1]}/{m[2]:.0e}"


def main(args) -> None:
    rows = []
    for n in args.sizes:
        rows.append(measure(n, args))
        print(f"  N = {n} done", file=sys.stderr, flush=True)
    report(rows, args)
    _accuracy(rows)


def measure(n: int, args) -> dict:
    """Timings and crossing accuracy for the loop with n bending modes."""
    import control

    (A, B, C, D), modes = pitch_loop(n)
    loop = (A, B, C, D)
    pc_sys = control.ss(A, B, C, D)
    (t_rl_fr, c_rl_fr), _ = best_of(lambda: prepare_loop(loop).response(OMEGA_2000), args.repeat)
    (t_rl, c_rl), rep = best_of(lambda: stability_margins(loop, modes=modes, criteria=Criteria()),
                                args.repeat)  # fmt: skip
    (t_rl_delay, c_rl_delay), _ = best_of(
        lambda: stability_margins(loop, delay=0.02, modes=modes, criteria=Criteria()),
        args.repeat,
    )
    (t_pc_fr, c_pc_fr), resp = best_of(lambda: control.frequency_response(pc_sys, OMEGA_2000),
                                       max(1, min(args.repeat, 3)))  # fmt: skip
    lw_pc = np.asarray(resp.complex).ravel()
    t_poly, poly, poly_err = python_control_margins(pc_sys)
    t_frd, frd, frd_err = python_control_margins(pc_sys, frd=True)
    row = dict(n=n, states=A.shape[0], t_rl_fr=t_rl_fr, t_rl=t_rl, t_rl_delay=t_rl_delay,
               t_pc_fr=t_pc_fr, c_rl_fr=c_rl_fr, c_rl=c_rl, c_rl_delay=c_rl_delay, c_pc_fr=c_pc_fr,
               t_poly=t_poly, poly_err=poly_err, t_frd=t_frd, frd_err=frd_err,
               stable=rep.stable, certified=rep.crossings.certified and rep.certificate.certified,
               n_gain=len(rep.crossings.gain), n_phase=len(rep.crossings.phase))  # fmt: skip
    if not args.no_reference:
        ref = Reference(A, B, C, D)
        row["ref_check"] = ref.check_against_dense_solves(np.random.default_rng(n))
        grid = reference_grid(A)
        t = time.perf_counter()
        rg, rp = reference_crossings(ref, grid)
        row.update(ref_points=grid.size, ref_time=time.perf_counter() - t,
                   ref_n=(rg.size, rp.size))  # fmt: skip
        ours = (rep.crossings.gain_frequencies, rep.crossings.phase_frequencies)
        l0 = complex(np.asarray(control.frequency_response(pc_sys, [0.0]).complex).ravel()[0])
        pcg = grid_crossings(OMEGA_2000, lw_pc, l0)
        for key, got in (("acc_rl", ours), ("acc_grid", pcg), ("acc_poly", poly),
                         ("acc_frd", frd)):  # fmt: skip
            if got is None:
                row[key] = None
                continue
            gg, gp = got
            if key in ("acc_poly", "acc_frd") and gp.size:  # apply the same |L| floor
                gp = gp[np.abs(ref(gp)) >= FLOOR]
            mg, mp = match(rg, gg), match(rp, gp)
            row[key] = (mg[0] + mp[0], mg[1] + mp[1], max(mg[2], mp[2]))
    return row


def _python_control_setup() -> str:
    import control

    try:
        import slycot

        sly = f"slycot {slycot.__version__}"
    except ImportError:
        sly = "NO slycot"
    used = "used" if control.exception.slycot_check() else "not used"
    return f"python-control {control.__version__}, {sly} ({used})"


def report(rows, args) -> None:
    print(
        f"{_python_control_setup()}; BLAS threads: {args.threads} for both; load average"
        f" {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores"
    )
    print(f"times are best of {args.repeat} (python-control FR best of"
          f" {max(1, min(args.repeat, 3))}), seconds; ratio = pc FR2000 / rl full")  # fmt: skip
    print("wall clock:")
    _table(rows, "t")
    print("CPU time of the process (time.process_time; not inflated by other processes' load):")
    _table(rows, "c")


def _table(rows, k) -> None:
    head = (
        f"{'N':>4} {'states':>6} | {'rl FR2000':>9} {'rl full':>8} {'+20 ms':>7} |"
        f" {'pc FR2000':>9} {'ratio':>6} | {'pc margins (poly)':>18} {'pc margins (FRD)':>17}"
        " | cross.  cert"
    )
    print(head)
    print("-" * len(head))
    for r in rows:
        poly = r["poly_err"] or f"{r['t_poly']:.3f}"
        frd = r["frd_err"] or f"{r['t_frd']:.3f}"
        print(f"{r['n']:>4} {r['states']:>6} | {r[k + '_rl_fr']:>9.4f} {r[k + '_rl']:>8.4f}"
              f" {r[k + '_rl_delay']:>7.4f} |"
              f" {r[k + '_pc_fr']:>9.3f} {r[k + '_pc_fr'] / r[k + '_rl']:>5.0f}x |"
              f" {poly:>18} {frd:>17} |"
              f" {r['n_gain']:>2}+{r['n_phase']:<3} {'yes' if r['certified'] else 'no'}")  # fmt: skip
    if len(rows) > 1:
        by_n = {r["n"]: r[k + "_rl"] for r in rows}
        if 50 in by_n and 200 in by_n:
            print(f"rocketlin complete analysis, N 50 → 200: ×{by_n[200] / by_n[50]:.1f}")


def _accuracy(rows) -> None:
    if "acc_rl" not in rows[0]:
        return
    print()
    print("Crossings against the dense reference: missed/spurious/max relative frequency error")
    head = (
        f"{'N':>4} {'ref pts':>8} {'ref s':>6} {'ref chk':>8} {'gain+phase':>10} |"
        f" {'rocketlin':>14} {'pc grid 2000':>14} {'pc poly':>14} {'pc FRD':>14}"
    )
    print(head)
    print("-" * len(head))
    for r in rows:
        g, p = r["ref_n"]
        print(f"{r['n']:>4} {r['ref_points']:>8} {r['ref_time']:>6.1f} {r['ref_check']:>8.0e}"
              f" {g:>4}+{p:<5} | {fmt_acc(r['acc_rl']):>14} {fmt_acc(r['acc_grid']):>14}"
              f" {fmt_acc(r['acc_poly']):>14} {fmt_acc(r['acc_frd']):>14}")  # fmt: skip


if __name__ == "__main__":
    main(ARGS)
