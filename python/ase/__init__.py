"""ase: aeroservoelastic modeling and analysis (the ase C++ library from Python).

    import ase
    p = ase.read_model("examples/data/free-flyer.json")   # or ase.Problem(M=..., K=..., Q=...)
    r = ase.analyze(p)                                     # fit, validated flutter, p-k, margins, gust
    r.flutter.open_loop.first_flutter_velocity
    ss = ase.state_space(p, 100.0)                         # A, B, C, D for scipy.signal

The results are the results JSON of the `ase` program (docs/results-format.md) as
nested ``Record`` objects (attribute and item access); numeric lists are numpy arrays.
Bad input raises ``ase.InvalidInput`` (a ValueError) with the library's message.
docs/python.md walks through the shipped data set.
"""

import json as _json

import numpy as _np

from ._core import (  # noqa: F401  (re-exported)
    Actuator,
    AeroTable,
    FitResult,
    GustRequest,
    InvalidInput,
    MarginRequest,
    Problem,
    Sensor,
    WriteError,
    __version__,
    compiled,
    fit,
    fit_minimum_state,
    fit_roger,
    read_model,
)
from . import _core

__all__ = [
    "Actuator", "AeroTable", "FitResult", "GustRequest", "InvalidInput", "MarginRequest", "Problem",
    "Record", "Sensor", "StateSpace", "WriteError", "analyze", "fit", "fit_minimum_state", "fit_roger",
    "read_model", "state_space", "validated_flutter",
]


class Record:
    """A results object: the keys of one JSON object as attributes (``r.flutter.pk``)
    and items (``r["flutter"]["pk"]``). ``to_dict()`` gives plain Python data back."""

    __slots__ = ("_d",)

    def __init__(self, d):
        object.__setattr__(self, "_d", d)

    def __getattr__(self, name):
        try:
            return self._d[name]
        except KeyError:
            raise AttributeError(
                f"result has no field '{name}' (fields: {', '.join(self._d)})") from None

    def __setattr__(self, name, value):
        raise AttributeError("ase results are read-only")

    def __getitem__(self, key):
        return self._d[key]

    def __contains__(self, key):
        return key in self._d

    def __iter__(self):
        return iter(self._d)

    def __len__(self):
        return len(self._d)

    def __dir__(self):
        return list(self._d)

    def keys(self):
        return self._d.keys()

    def items(self):
        return self._d.items()

    def get(self, key, default=None):
        return self._d.get(key, default)

    def to_dict(self):
        return {k: _plain(v) for k, v in self._d.items()}

    def __repr__(self):
        inner = ", ".join(f"{k}={_short(v)}" for k, v in self._d.items())
        return f"Record({inner})"


def _short(v):
    if isinstance(v, Record):
        return "Record(...)"
    if isinstance(v, _np.ndarray):
        return f"array(shape={v.shape})"
    if isinstance(v, list):
        return f"[{len(v)} items]"
    return repr(v)


def _plain(v):
    if isinstance(v, Record):
        return v.to_dict()
    if isinstance(v, _np.ndarray):
        return v.tolist()
    if isinstance(v, list):
        return [_plain(x) for x in v]
    return v


def _is_number(x):
    return isinstance(x, (int, float)) and not isinstance(x, bool)


def _convert(x):
    """JSON data -> Record / numpy / Python: an object becomes a Record; a non-empty list
    of numbers a 1-D numpy array (int or float); a list of equal-length number lists a
    2-D array; lists holding null (an undefined entry, e.g. a derivative that does not
    exist) stay lists with None, never NaN."""
    if isinstance(x, dict):
        return Record({k: _convert(v) for k, v in x.items()})
    if isinstance(x, list):
        if x and all(_is_number(v) for v in x):
            return _np.array(x, dtype=int if all(isinstance(v, int) for v in x) else float)
        if (x and all(isinstance(v, list) and v and all(_is_number(e) for e in v) for v in x)
                and len({len(v) for v in x}) == 1):
            return _np.array(x, dtype=float)
        return [_convert(v) for v in x]
    return x


def analyze(problem, *, flutter=True, margins=True, gust=True, threads=1, plot_data=False,
            max_sweep_gib=2.0, progress=None):
    """The whole analysis of a Problem (ase::analysis::analyze, the `ase` program's run):
    the problem's fit ("rfa"), flutter validated against p-k ("flutter": open_loop,
    closed_loop, validation, pk, sensitivities), margins and gust RMS where requested,
    plus name, status, message, findings and sizes. The GIL is released while it runs.

    progress: optional callable ``progress(stage, fraction, message, kind, step, total)``
    (kind "begin", "step" or "end"), called from one thread at a time with the GIL held;
    an exception it raises is raised again when the analysis returns."""
    text = _core._analyze_json(problem, flutter=flutter, margins=margins, gust=gust, threads=threads,
                               plot_data=plot_data, max_sweep_gib=max_sweep_gib, progress=progress)
    return _convert(_json.loads(text))


def validated_flutter(problem, *, threads=1, progress=None):
    """The flutter part of analyze() alone: ``.validation`` is the validated answer (the
    state-space flutter onset checked against p-k on the same tabulated data, with every
    attempt and crossing compared), ``.open_loop``, ``.closed_loop`` and ``.pk`` beside it."""
    return analyze(problem, margins=False, gust=False, threads=threads, progress=progress).flutter


class StateSpace:
    """The gain-open vehicle at one velocity (what ``ase --export-state-space`` writes):
    dx/dt = A x + B u, y = C x + D u, with the names of states, inputs and outputs
    (sensors or control outputs first, then section loads). ``to_scipy()`` gives a
    scipy.signal.StateSpace."""

    def __init__(self, A, B, C, D, state_names, input_names, output_names, feedback_outputs,
                 load_outputs, velocity):
        self.A, self.B, self.C, self.D = A, B, C, D
        self.state_names = list(state_names)
        self.input_names = list(input_names)
        self.output_names = list(output_names)
        self.feedback_outputs = int(feedback_outputs)
        self.load_outputs = int(load_outputs)
        self.velocity = float(velocity)

    def input(self, name):
        """Index of the input called `name`."""
        return self.input_names.index(name)

    def output(self, name):
        """Index of the output called `name`."""
        return self.output_names.index(name)

    def to_scipy(self):
        import scipy.signal
        return scipy.signal.StateSpace(self.A, self.B, self.C, self.D)

    def __repr__(self):
        return (f"ase.StateSpace(V={self.velocity:g}, {self.A.shape[0]} states, inputs {self.input_names}, "
                f"outputs {self.output_names})")


def state_space(problem, velocity, fit=None):
    """The exported vehicle of `problem` at `velocity` on the problem's state-space model (the
    model every analysis uses: its own fit validated against p-k, or the validation's fit when it
    does not pass), or on `fit`, a FitResult of the same table."""
    parts = _core._state_space(problem, float(velocity), fit)
    return StateSpace(*parts, velocity=velocity)
