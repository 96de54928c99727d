"""perinet: peridynamics of electrospun nanofibre networks with van der Waals forces.

The Python face of the perinet engine (units: LAMMPS ``units nano`` everywhere: nm, ns,
ag, nm/ns, pN, zJ, MPa)::

    import perinet
    scene = perinet.load("scenes/s2_biaxial_vdw.toml")    # or perinet.loads(toml_text)
    scene.check()["dt_ns"]                                # what `perinet check` prints
    result = scene.run(out="out", threads=2, progress=print)
    result.history["force_x_pN"]                          # NumPy arrays by column
    result.summary["peak_force_x_pN"]
    result.frames[-1].positions                           # (nodes, 3)

A bad scene raises :class:`SceneError` (a ``ValueError``) with the message of the CLI. A run
releases the GIL; Ctrl-C stops it at its next history row, after it has written what it has
(history, summary, a checkpoint when the scene asks for them), and raises
``KeyboardInterrupt``.
"""
from __future__ import annotations

import os
import tempfile
from dataclasses import dataclass
from typing import Any, Callable, Dict, Iterable, List, Optional, Sequence, Tuple, Union

import numpy as np

from . import _perinet
from ._perinet import RunError, SceneError

__all__ = [
    "DEFAULT_SCENE_TOML",
    "Frame",
    "Result",
    "RunError",
    "Scene",
    "SceneError",
    "default_scene",
    "load",
    "loads",
    "run",
]
__version__ = _perinet.__version__

#: The text of the built-in default scene (S2: RVE, biaxial, vdW on).
DEFAULT_SCENE_TOML: str = _perinet.DEFAULT_SCENE_TOML

PathLike = Union[str, "os.PathLike[str]"]


@dataclass(frozen=True)
class Frame:
    """One VTK frame of a run: positions (nm) and velocities (nm/ns) as (nodes, 3) arrays,
    damage (fraction of each node's bonds broken) as (nodes,)."""

    time: float
    step: int
    positions: np.ndarray
    velocities: np.ndarray
    damage: np.ndarray


@dataclass(frozen=True)
class Result:
    """What a run returns: ``history`` (one NumPy array per column of history.csv),
    ``summary`` (summary.json as a dict), ``frames`` (the VTK frames, in time order) and
    ``out`` (the output folder, None when the run wrote to a temporary one)."""

    history: Dict[str, np.ndarray]
    summary: Dict[str, Any]
    frames: List[Frame]
    out: Optional[str]

    def dataframe(self):
        """The history as a pandas DataFrame (needs pandas)."""
        try:
            import pandas as pd
        except ImportError as e:
            raise ImportError(
                "Result.dataframe() needs pandas (pip install pandas); "
                "Result.history holds the same columns as NumPy arrays"
            ) from e
        return pd.DataFrame(self.history)


def _floats(buf: bytearray, cols: int = 0) -> np.ndarray:
    a = np.frombuffer(buf, dtype=np.float64)
    return a.reshape(-1, cols) if cols else a


class Scene:
    """A validated scene. Make one with :func:`load`, :func:`loads` or :func:`default_scene`."""

    def __init__(self, native: "_perinet.Scene"):
        self._native = native

    def __repr__(self) -> str:
        return f"perinet.Scene({self.path!r}, title={self.title!r})"

    @property
    def path(self) -> str:
        """The file the scene came from (or the name it was given)."""
        return self._native.path

    @property
    def title(self) -> str:
        return self._native.title

    def to_dict(self) -> Dict[str, Any]:
        """Every field of the scene, defaults filled in."""
        return self._native.to_dict()

    def check(self) -> Dict[str, Any]:
        """The pre-flight of ``perinet check``: what follows from the scene (micromodulus
        calibration, node volume and mass, the stable time step and the step used, the strain
        length of each direction, counts, the dimensionless vdW strength), the state the run
        starts from (``initial``), a few timed steps (``probe``, ``estimate``) and
        ``warnings``. Every key names its unit (``dt_ns``, ``dt_bound_ns``)."""
        return self._native.check()

    def run(
        self,
        out: Optional[PathLike] = None,
        threads: int = 0,
        progress: Optional[Callable[[Dict[str, Any]], Any]] = None,
    ) -> Result:
        """Runs the scene; see :func:`run`."""
        return run(self, out=out, threads=threads, progress=progress)

    def forces(self, strain: Tuple[float, float] = (0.0, 0.0)) -> Dict[str, Any]:
        """Forces at a uniform strain (exx, eyy) about the origin, as ``perinet forces``:
        ``forces`` (nodes, 3) in pN, ``fibre`` (nodes,), the energy of each effect
        (``elastic_zJ``, ``vdw_zJ``, ``total_zJ``) and the cut-plane forces
        (``cut_force_x0_pN``, ``cut_force_y0_pN``)."""
        exx, eyy = (float(s) for s in strain)
        f, fibre, rest = self._native.forces(exx, eyy)
        out = dict(rest)
        out["forces"] = _floats(f, 3)
        out["fibre"] = np.frombuffer(fibre, dtype=np.int64)
        return out

    def export_lammps(
        self,
        out: PathLike,
        deck: str = "forces",
        strain: Optional[Tuple[float, float]] = None,
        drop: Iterable[str] = (),
    ) -> Dict[str, Any]:
        """As ``perinet export-lammps``: writes the LAMMPS data file, the deck (``"forces"``
        or ``"run"``) and the equivalent scene into ``out``; ``drop`` removes effects first
        (``"vdw"``, ``"breakage"``, ``"contact"``, ``"crosslinks"``). Returns the sizes,
        the paths written and the warnings."""
        s = None if strain is None else (float(strain[0]), float(strain[1]))
        return self._native.export_lammps(os.fspath(out), deck, s, list(drop))


def load(path: PathLike) -> Scene:
    """Reads and validates a scene file (raises SceneError as the CLI would refuse it)."""
    return Scene(_perinet.load_file(os.fspath(path)))


def loads(text: str, path: PathLike = "<string>") -> Scene:
    """Parses and validates scene TOML text; ``path`` names it in messages and anchors the
    relative paths inside it (e.g. a node table)."""
    return Scene(_perinet.load_toml(text, os.fspath(path)))


def default_scene() -> Scene:
    """The built-in scene of ``perinet run`` without arguments (S2)."""
    return Scene(_perinet.default_scene())


def run(
    scene: Scene,
    out: Optional[PathLike] = None,
    threads: int = 0,
    progress: Optional[Callable[[Dict[str, Any]], Any]] = None,
) -> Result:
    """Runs ``scene`` and returns its :class:`Result`.

    ``out``: the output folder (history.csv, summary.json, VTK frames, ...), as ``perinet run
    --out``; None runs in a temporary folder that is removed afterwards. ``threads``: worker
    threads, 0 for one per core. ``progress``: called on the calling thread at every history
    row with a dict (``step``, ``steps``, ``time_ns``, ``strain``, ``force_x_pN``,
    ``force_y_pN``, ``broken_bonds``); if it raises, the run stops at the next row and the
    exception propagates. The GIL is released while the engine runs; Ctrl-C stops the run
    the same way and raises KeyboardInterrupt. A run that fails raises RunError.
    """
    if not isinstance(scene, Scene):
        raise TypeError(f"run() needs a perinet.Scene, got {type(scene).__name__}")
    if threads < 0:
        raise ValueError(f"threads = {threads}: must be >= 0 (0: one per core)")
    if out is None:
        with tempfile.TemporaryDirectory(prefix="perinet-") as tmp:
            return _run(scene, tmp, threads, progress, keep=False)
    os.makedirs(out, exist_ok=True)
    return _run(scene, os.fspath(out), threads, progress, keep=True)


def _run(scene: Scene, out: str, threads: int, progress, keep: bool) -> Result:
    import json

    summary, history, frames = _perinet.run(scene._native, out, threads, progress)
    cols = {}
    for name, kind, buf in history:
        cols[name] = np.frombuffer(buf, dtype=np.int64 if kind == "i" else np.float64)
    fr = [
        Frame(time=t, step=s, positions=_floats(x, 3), velocities=_floats(v, 3), damage=_floats(d))
        for (t, s, x, v, d) in frames
    ]
    return Result(history=cols, summary=json.loads(summary), frames=fr, out=out if keep else None)
