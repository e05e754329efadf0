"""Named linear systems: the state-space value object every layer passes on.

A :class:`LinearSystem` is ``ẋ = A x + B u, y = C x + D u`` (continuous, ``dt is None``) or
``x[k+1] = A x[k] + B u[k]`` (discrete, sample time ``dt`` in s), with a name on every state,
input and output (``bend3.q``, ``tvc.pitch.delta``, ``gyro.aft.rate``). Loops are assembled and
broken by these names (``rocketlin.loops``). Conversion to and from ``control.StateSpace`` keeps
the names; python-control (which imports matplotlib) is imported only inside those methods.
python-control forbids ``.`` in signal names, so its view writes ``:`` in its place
(``tvc:pitch:delta``) and :meth:`LinearSystem.from_control` maps ``:`` back to ``.``.

Arrays are read-only; operations return new systems.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ._frozen import frozen_array, value_object
from .errors import ModelError

__all__ = ["LinearSystem"]


@value_object
@dataclass(frozen=True)
class LinearSystem:
    """A state-space system with named signals.

    Parameters
    ----------
    A, B, C, D : ndarray
        Shapes (n, n), (n, m), (p, n), (p, m).
    states, inputs, outputs : tuple of str
        Names, lengths n, m and p, each unique.
    dt : float or None
        Sample time in s for a discrete system; None for continuous time.
    name : str
        Name of the system (for messages).

    Examples
    --------
    The first-order lag G(s) = 2/(s + 2) (unit DC gain). Its repr names the signals, not the
    matrices; an equal copy compares equal, element by element:

    >>> import numpy as np
    >>> from rocketlin import LinearSystem
    >>> g = LinearSystem(np.array([[-2.0]]), np.array([[1.0]]), np.array([[2.0]]),
    ...                  np.zeros((1, 1)), ("x",), ("u",), ("y",), name="G")
    >>> g
    LinearSystem('G': 1 states, 1 inputs [u], 1 outputs [y], continuous)
    >>> float((g.D - g.C @ np.linalg.solve(g.A, g.B))[0, 0])  # DC gain
    1.0
    >>> g == LinearSystem(g.A.copy(), g.B, g.C, g.D, g.states, g.inputs, g.outputs, name="G")
    True
    >>> g._repr_html_().startswith("<table>")  # what a notebook shows
    True
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    states: tuple[str, ...]
    inputs: tuple[str, ...]
    outputs: tuple[str, ...]
    dt: float | None = None
    name: str = ""

    def __repr__(self) -> str:
        kind = "continuous" if self.dt is None else f"discrete, dt = {self.dt:g} s"
        return (
            f"LinearSystem({self.name!r}: {self.nstates} states, {len(self.inputs)} inputs"
            f" {_names(self.inputs)}, {len(self.outputs)} outputs {_names(self.outputs)}, {kind})"
        )

    def _html_rows(self):
        kind = "continuous" if self.dt is None else f"discrete, dt = {self.dt:g} s"
        rows = [
            ("states", f"{self.nstates}: {_names(self.states)}"),
            ("inputs", f"{len(self.inputs)}: {_names(self.inputs)}"),
            ("outputs", f"{len(self.outputs)}: {_names(self.outputs)}"),
            ("time", kind),
        ]
        return "", rows, None

    def __post_init__(self) -> None:
        n, m, p = len(self.states), len(self.inputs), len(self.outputs)
        for attr, shape in (("A", (n, n)), ("B", (n, m)), ("C", (p, n)), ("D", (p, m))):
            arr = np.asarray(getattr(self, attr), dtype=float)
            if arr.size == 0:
                arr = arr.reshape(shape)
            if arr.shape != shape:
                raise ModelError(
                    f"system {self.name!r}: {attr} must have shape {shape} for {n} states, "
                    f"{m} inputs and {p} outputs; got {arr.shape}"
                )
            if not np.all(np.isfinite(arr)):
                raise ModelError(f"system {self.name!r}: {attr} contains NaN or infinite entries")
            object.__setattr__(self, attr, frozen_array(arr))
        for attr in ("states", "inputs", "outputs"):
            names = tuple(str(s) for s in getattr(self, attr))
            dup = sorted({s for s in names if names.count(s) > 1})
            if dup:
                raise ModelError(f"system {self.name!r}: duplicate {attr[:-1]} names {dup}")
            object.__setattr__(self, attr, names)
        if self.dt is not None and not (np.isfinite(self.dt) and self.dt > 0):
            raise ModelError(
                f"system {self.name!r}: dt must be a positive sample time in s or None"
            )

    # ----------------------------------------------------------------- sizes and lookup
    @property
    def nstates(self) -> int:
        """Number of states n."""
        return len(self.states)

    @property
    def ninputs(self) -> int:
        """Number of inputs m."""
        return len(self.inputs)

    @property
    def noutputs(self) -> int:
        """Number of outputs p."""
        return len(self.outputs)

    @property
    def is_discrete(self) -> bool:
        """True for a sampled system."""
        return self.dt is not None

    def input_index(self, name: str) -> int:
        """Index of input ``name``."""
        return _index(self.inputs, name, "input", self.name)

    def output_index(self, name: str) -> int:
        """Index of output ``name``."""
        return _index(self.outputs, name, "output", self.name)

    def state_index(self, name: str) -> int:
        """Index of state ``name``."""
        return _index(self.states, name, "state", self.name)

    # ----------------------------------------------------------------- transformations
    def subsystem(
        self, *, inputs: Sequence[str] | None = None, outputs: Sequence[str] | None = None
    ) -> LinearSystem:
        """The system restricted to the named inputs and outputs (same states)."""
        ii = [self.input_index(s) for s in inputs] if inputs is not None else range(self.ninputs)
        oo = (
            [self.output_index(s) for s in outputs] if outputs is not None else range(self.noutputs)
        )
        ii, oo = list(ii), list(oo)
        return LinearSystem(
            self.A,
            self.B[:, ii],
            self.C[oo, :],
            self.D[np.ix_(oo, ii)],
            self.states,
            tuple(self.inputs[i] for i in ii),
            tuple(self.outputs[o] for o in oo),
            dt=self.dt,
            name=self.name,
        )

    def renamed(
        self,
        *,
        states: Sequence[str] | None = None,
        inputs: Sequence[str] | None = None,
        outputs: Sequence[str] | None = None,
        name: str | None = None,
    ) -> LinearSystem:
        """The same system with new signal names."""
        return LinearSystem(
            self.A,
            self.B,
            self.C,
            self.D,
            tuple(states) if states is not None else self.states,
            tuple(inputs) if inputs is not None else self.inputs,
            tuple(outputs) if outputs is not None else self.outputs,
            dt=self.dt,
            name=self.name if name is None else name,
        )

    # ----------------------------------------------------------------- analysis basics
    def poles(self) -> np.ndarray:
        """Eigenvalues of A (rad/s for continuous systems), shape (n,)."""
        return np.linalg.eigvals(self.A) if self.nstates else np.zeros(0, complex)

    def evaluate(self, s: complex | np.ndarray) -> np.ndarray:
        """Transfer matrix G(s) = C (sI − A)⁻¹ B + D by dense solves; shape (n_s, p, m).

        A reference implementation (O(n³) per point); ``rocketlin.analysis`` has the fast one.
        """
        s = np.atleast_1d(np.asarray(s, dtype=complex))
        out = np.empty((s.size, self.noutputs, self.ninputs), dtype=complex)
        eye = np.eye(self.nstates)
        for k, sk in enumerate(s):
            if self.nstates:
                out[k] = self.C @ np.linalg.solve(sk * eye - self.A, self.B) + self.D
            else:
                out[k] = self.D
        return out

    def frequency_response(self, omega: np.ndarray) -> np.ndarray:
        """G(jω) (continuous) or G(e^{jωdt}) (discrete); omega rad/s; shape (n_ω, p, m)."""
        omega = np.atleast_1d(np.asarray(omega, dtype=float))
        z = np.exp(1j * omega * self.dt) if self.dt is not None else 1j * omega
        return self.evaluate(z)

    # ----------------------------------------------------------------- interop
    def to_control(self):
        """A ``control.StateSpace`` with the same matrices and signal names (``.`` written ``:``)."""
        import control  # lazy: python-control imports matplotlib

        return control.ss(
            np.array(self.A),
            np.array(self.B),
            np.array(self.C),
            np.array(self.D),
            dt=0 if self.dt is None else self.dt,
            states=[_to_control_name(n) for n in self.states],
            inputs=[_to_control_name(n) for n in self.inputs],
            outputs=[_to_control_name(n) for n in self.outputs],
            name=_to_control_name(self.name) if self.name else None,
        )

    @classmethod
    def from_control(cls, sys, *, name: str | None = None) -> LinearSystem:
        """Build from a ``control.StateSpace`` or ``TransferFunction``, keeping its names."""
        import control  # lazy

        if isinstance(sys, control.TransferFunction):
            sys = control.tf2ss(sys)
        if not isinstance(sys, control.StateSpace):
            raise ModelError(f"expected a control.StateSpace or TransferFunction, got {type(sys)}")
        dt = (
            None if (sys.dt is None or sys.dt == 0) else (None if sys.dt is True else float(sys.dt))
        )
        if sys.dt is True:
            raise ModelError("discrete system with unspecified sample time (dt=True); give dt in s")
        return cls(
            np.asarray(sys.A),
            np.asarray(sys.B),
            np.asarray(sys.C),
            np.asarray(sys.D),
            tuple(_from_control_name(n) for n in sys.state_labels),
            tuple(_from_control_name(n) for n in sys.input_labels),
            tuple(_from_control_name(n) for n in sys.output_labels),
            dt=dt,
            name=name if name is not None else _from_control_name(sys.name or ""),
        )

    @classmethod
    def from_arrays(
        cls,
        A,
        B,
        C,
        D,
        *,
        states: Sequence[str] | None = None,
        inputs: Sequence[str] | None = None,
        outputs: Sequence[str] | None = None,
        dt: float | None = None,
        name: str = "",
    ) -> LinearSystem:
        """Build from plain arrays, naming unnamed signals ``x0…``, ``u0…``, ``y0…``."""
        A = np.atleast_2d(np.asarray(A, dtype=float)) if np.size(A) else np.zeros((0, 0))
        D = np.atleast_2d(np.asarray(D, dtype=float))
        n = A.shape[0]
        B = np.asarray(B, dtype=float)
        C = np.asarray(C, dtype=float)
        if n == 0:
            B, C = np.zeros((0, D.shape[1])), np.zeros((D.shape[0], 0))
        if B.ndim == 1:
            B = B.reshape(-1, 1)
        if C.ndim == 1:
            C = C.reshape(1, -1)
        m, p = B.shape[1], C.shape[0]
        return cls(
            A,
            B,
            C,
            D,
            tuple(states) if states is not None else tuple(f"x{i}" for i in range(n)),
            tuple(inputs) if inputs is not None else tuple(f"u{i}" for i in range(m)),
            tuple(outputs) if outputs is not None else tuple(f"y{i}" for i in range(p)),
            dt=dt,
            name=name,
        )


def _to_control_name(name: str) -> str:
    return name.replace(".", ":")


def _from_control_name(name: str) -> str:
    return name.replace(":", ".")


def _index(names: tuple[str, ...], name: str, what: str, sysname: str) -> int:
    try:
        return names.index(name)
    except ValueError:
        raise ModelError(
            f"system {sysname!r} has no {what} {name!r}; its {what}s are {list(names)}"
        ) from None


def _names(names, limit: int = 4) -> str:
    shown = ", ".join(names[:limit])
    return f"[{shown}{', …' if len(names) > limit else ''}]"
