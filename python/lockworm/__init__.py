"""lockworm from Python: scenes as dicts, runs, their outputs as numpy arrays,
and a Simulation stepped from a notebook for closed-loop experiments.

The compiled half (_lockworm) is the same scene reader, run and rig the
``lockworm`` program uses, so a scene run here writes the same files, byte
for byte, as ``lockworm run`` does. See python/README.md.
"""

import csv
import json
import os
from collections.abc import Mapping
from functools import cached_property

import numpy as np

from . import _lockworm

__all__ = ["Scene", "load_scene", "check", "run", "read_outputs", "Run", "Table", "Simulation", "muscle_names"]

#: The 95 body-wall muscles, in the order of muscles.csv and muscle_activations().
muscle_names = list(_lockworm.muscle_names)


class Scene(dict):
    """A scene document (docs/scene.md) that remembers the file it came from.

    ``source`` names the scene in error messages and in summary.json, and its
    folder is where relative paths in the scene (driver.network,
    driver.connectome_dir) start from. A plain dict works too; its source is
    ``"<scene>"`` and its relative paths start from the working folder.
    """

    def __init__(self, document=(), source="<scene>"):
        super().__init__(document)
        self.source = source


def load_scene(path):
    """The scene file at ``path`` as a :class:`Scene` (a dict), unchecked:
    change it, then :func:`check`, :func:`run` or :class:`Simulation` it."""
    path = os.fspath(path)
    return Scene(json.loads(_lockworm.document_text(path)), source=path)


def _json_default(value):
    # numpy numbers and arrays, as a sweep over np.linspace hands them over.
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    raise TypeError(f"{type(value).__name__} is not a JSON value")


def _scene_arguments(scene, set=None, duration=None):
    """(file, text, source, settings) of a scene given as a path or a dict,
    with ``set`` ({"key.path": value}) and ``duration`` as the program's
    --set and --duration."""
    settings = [f"{key}={json.dumps(value, default=_json_default)}" for key, value in (set or {}).items()]
    if duration is not None and not duration > 0:
        raise ValueError(f"duration: {duration} is not allowed; allowed: > 0 simulated seconds")
    settings = _lockworm.scene_settings(settings, "", float(duration or 0.0))
    if isinstance(scene, Mapping):
        text = json.dumps(scene, default=_json_default)
        return None, text, getattr(scene, "source", "<scene>"), settings
    if isinstance(scene, (str, os.PathLike)):
        path = os.fspath(scene)
        return path, "", path, settings
    raise TypeError(f"scene: a dict or a scene file's path, not {type(scene).__name__}")


def check(scene, set=None, duration=None):
    """Checks a scene as ``lockworm check`` does (every key, the body, the
    circuit); returns its "ok (...)" line. A bad scene raises ValueError
    naming the file and the key, and what is allowed."""
    return _lockworm.check(*_scene_arguments(scene, set, duration))


def run(scene, out, backend=None, duration=None, set=None, report=True):
    """Runs a scene (a dict or a scene file) to the end, as ``lockworm run
    SCENE --out OUT [--backend B] [--duration S] [--set K=V ...]`` does, and
    returns its summary (summary.json) as a dict. The outputs are written
    through a staging folder that becomes ``out`` only when the run ends;
    :func:`read_outputs` reads them. ``report=False`` leaves out report.html.
    The GIL is released while it runs; Ctrl-C stops it with nothing written."""
    file, text, source, settings = _scene_arguments(scene, set, duration)
    out = os.fspath(out)
    _lockworm.run(file, text, source, out, backend or "", settings, report)
    with open(os.path.join(out, "summary.json")) as f:
        return json.load(f)


class Table:
    """One output table (a CSV file of the run): ``columns`` (the header's
    names), ``table["AVB_mV"]`` one column as a numpy array, ``values`` the
    whole table as a 2-D float64 array (rows x columns) when every column is
    numeric. Empty cells are NaN; a text column is an array of str."""

    def __init__(self, path):
        self.path = os.fspath(path)
        with open(self.path, newline="") as f:
            self.columns = next(csv.reader(f))
        try:
            self._values = np.loadtxt(self.path, delimiter=",", skiprows=1, ndmin=2)
            if self._values.size == 0:
                self._values = self._values.reshape(0, len(self.columns))
            self._columns = None
        except ValueError:  # text or empty cells (stimuli.csv)
            self._values = None
            with open(self.path, newline="") as f:
                rows = list(csv.reader(f))[1:]
            self._columns = {name: _column([r[c] for r in rows]) for c, name in enumerate(self.columns)}

    def __len__(self):
        return self._values.shape[0] if self._values is not None else len(next(iter(self._columns.values()), []))

    def __getitem__(self, name):
        if name not in self.columns:
            raise KeyError(f"{self.path}: no column {name!r}; columns: {', '.join(self.columns[:8])}"
                           + (" ..." if len(self.columns) > 8 else ""))
        if self._values is not None:
            return self._values[:, self.columns.index(name)]
        return self._columns[name]

    @property
    def values(self):
        if self._values is None:
            raise ValueError(f"{self.path}: has text columns; read them one by one (table[name])")
        return self._values

    @property
    def time(self):
        return self["time_s"]

    def __repr__(self):
        return f"<lockworm.Table {os.path.basename(self.path)}: {len(self)} rows x {len(self.columns)} columns>"


def _column(cells):
    try:
        return np.array([float(c) if c != "" else np.nan for c in cells], dtype=float)
    except ValueError:
        return np.array(cells, dtype=str)


class Run:
    """The outputs of a finished run in ``folder`` (what lockworm run
    writes): ``summary`` and ``scene`` (the resolved scene) as dicts, each
    table as a :class:`Table` (``trajectory``, ``neurons``, ``muscles``,
    ``stimuli``; None when the run has no such table), read when first used."""

    def __init__(self, folder):
        self.folder = os.fspath(folder)
        if not os.path.isfile(os.path.join(self.folder, "summary.json")):
            raise ValueError(f"{self.folder}: not the output folder of a lockworm run (no summary.json)")

    def _table(self, name):
        path = os.path.join(self.folder, name)
        return Table(path) if os.path.exists(path) else None

    @cached_property
    def summary(self):
        with open(os.path.join(self.folder, "summary.json")) as f:
            return json.load(f)

    @cached_property
    def scene(self):
        with open(os.path.join(self.folder, "scene.resolved.json")) as f:
            return json.load(f)

    trajectory = cached_property(lambda self: self._table("trajectory.csv"))
    neurons = cached_property(lambda self: self._table("neurons.csv"))
    muscles = cached_property(lambda self: self._table("muscles.csv"))
    stimuli = cached_property(lambda self: self._table("stimuli.csv"))

    @property
    def time(self):
        """Simulated time of each recorded body frame (s)."""
        return self.trajectory.time

    def positions(self):
        """Node positions of each recorded frame: frames x nodes x 3 (m)."""
        v = self.trajectory.values[:, 1:]
        return v.reshape(v.shape[0], -1, 3)

    @property
    def neuron_names(self):
        """The neurons of neurons.csv, in its column order (empty for a sine run)."""
        return [c[:-3] for c in self.neurons.columns[1:]] if self.neurons is not None else []

    def __repr__(self):
        return f"<lockworm.Run {self.folder}>"


def read_outputs(folder):
    """The outputs of the run in ``folder`` as a :class:`Run`."""
    return Run(folder)


class Simulation:
    """A neural scene stepped from Python, for closed-loop experiments: the
    same rig (circuit, backend, sensory encoder, closed loop, body) a run
    builds, advanced ``step(n)`` neural steps at a time, read and stimulated
    in between. Nothing is written to disk.

    ``scene`` is a dict or a scene file; ``backend``, ``set`` as for :func:`run`.
    The scene's own stimuli act as in a run; :meth:`touch` and :meth:`inject`
    add more from Python.
    """

    def __init__(self, scene, backend=None, set=None):
        file, text, source, settings = _scene_arguments(scene, set)
        self._sim = _lockworm.Simulation(file, text, source, settings, backend or "")
        #: Neuron names, in the order of neuron_voltages() (and of neurons.csv).
        self.neuron_names = list(self._sim.neuron_names)
        self.muscle_names = muscle_names

    def step(self, n=1):
        """Advances ``n`` neural steps, each with its physics steps (GIL released;
        Ctrl-C stops between two steps)."""
        self._sim.step(int(n))
        return self

    def advance(self, seconds):
        """Advances by ``seconds`` of simulated time (a whole number of neural steps)."""
        return self.step(int(round(seconds / self.neural_dt)))

    @property
    def time(self):
        """Simulated time (s)."""
        return self._sim.time

    @property
    def neural_steps(self):
        return self._sim.neural_steps

    @property
    def neural_dt(self):
        """Seconds per neural step (driver.neural_dt_s)."""
        return self._sim.neural_dt

    @property
    def backend(self):
        return self._sim.backend

    def body_positions(self):
        """Node positions now: nodes x 3 (m), the order of trajectory.csv."""
        return self._sim.body_positions()

    def midline(self):
        """The midline in the floor plane now, head first: points x 2 (m)."""
        return self._sim.midline()

    def neuron_voltages(self):
        """Membrane potential of each neuron after the last step (mV), as neurons.csv."""
        return self._sim.neuron_voltages()

    def voltage(self, neuron):
        """One neuron's membrane potential (mV)."""
        return float(self.neuron_voltages()[self._index(neuron)])

    def muscle_activations(self):
        """Engine theta of the 95 muscles after the last step (0..theta_max), as
        muscles.csv; the body receives muscle_gain x theta one neural step later."""
        return self._sim.muscle_activations()

    def add_stimulus(self, stimulus):
        """Adds one element of a scene's stimuli[] (a dict, docs/scene.md), read
        and checked as the scene's own are; a ``time_s`` in it is simulated time.
        A bad key raises ValueError naming it."""
        self._sim.add_stimulus(json.dumps(stimulus, default=_json_default), "add_stimulus")
        return self

    def touch(self, position=0.1, force_uN=None, duration_s=None, kind="gentle"):
        """A touch from now on: ``kind`` gentle (ALM/AVM on the anterior half,
        PLM/PVM on the posterior), harsh (FLP, PVD) or tap (every gentle touch
        neuron), at ``position`` along the body (0 head, 1 tail; not for a
        tap), as the scene's stimuli[] element of that type starting now
        would; ``force_uN`` and ``duration_s`` default as there."""
        types = {"gentle": "touch", "harsh": "harsh_touch", "tap": "tap"}
        if kind not in types:
            raise ValueError(f"touch: kind {kind!r} is not allowed; allowed: gentle, harsh, tap")
        element = {"type": types[kind], "time_s": self.time}
        if kind != "tap":
            element["position"] = position
        if force_uN is not None:
            element["force_uN"] = force_uN
        if duration_s is not None:
            element["duration_s"] = duration_s
        return self.add_stimulus(element)

    def inject(self, neuron, mV):
        """Adds ``mV`` of drive (as the sensory encoder's drive, I/gL) to
        ``neuron`` at every following step until set back with ``inject(neuron, 0)``."""
        self._sim.inject(neuron, float(mV))
        return self

    def _index(self, neuron):
        try:
            return self.neuron_names.index(neuron)
        except ValueError:
            raise ValueError(f"{neuron!r} is not a neuron of this circuit") from None

    def __repr__(self):
        return f"<lockworm.Simulation {self.backend}, t = {self.time:.4f} s, {len(self.neuron_names)} neurons>"
