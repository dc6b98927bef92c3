"""fjm: flexible-joint manipulators from Python.

The compiled part (``fjm._fjm``, Rust) does the work; this package adds the result object,
pandas and MATLAB export. API reference: docs/python.md in the fjm repository.

>>> import fjm
>>> robot = fjm.Robot.from_urdf("robots/planar2/planar2.urdf")   # doctest: +SKIP
>>> robot.mass_matrix([0.1, 0.2])                                 # doctest: +SKIP
"""

from __future__ import annotations

import os
from typing import Any, Dict, Mapping, Optional, Union

import numpy as np

from ._fjm import (
    __version__,
    Controller,
    ControllerError,
    DivergedError,
    DriveFileError,
    Error,
    Plant,
    PrecheckError,
    Robot,
    RunData,
    ScenarioError,
    UrdfError,
    _run,
    _sweep,
    get_threads,
    set_threads,
)
from ._result import RunResult

__all__ = [
    "__version__",
    "Controller",
    "ControllerError",
    "DivergedError",
    "DriveFileError",
    "Error",
    "Plant",
    "PrecheckError",
    "Robot",
    "RunResult",
    "ScenarioError",
    "UrdfError",
    "get_threads",
    "run",
    "set_threads",
    "sweep",
]


def run(
    scenario: Union[str, os.PathLike, Mapping[str, Any]],
    overrides: Optional[Mapping[str, Any]] = None,
    *,
    out: Optional[Union[str, os.PathLike]] = None,
    plots: bool = False,
    force: bool = False,
    base_dir: Optional[Union[str, os.PathLike]] = None,
    raise_on_divergence: bool = True,
    controller: Optional[Any] = None,
) -> RunResult:
    """Runs one scenario closed loop, as ``fjm run`` does, and returns its result.

    scenario: a path to a scenario file, its TOML text (a string with a newline) or a dict
        with the same keys (docs/scenario-format.md). Robot paths of text and dicts are
        relative to ``base_dir`` (default: the current directory); of a file, to the file.
    overrides: ``{"dotted.path": value}`` applied before the run, as ``fjm sweep --param``
        (e.g. ``{"controller.kappa": 2.0, "timing.duration": 1.0}``).
    out: also write trajectory.csv, summary.json (and plots with ``plots=True``) there.
    force: run even when the pre-run sampled-data check refuses the design.
    raise_on_divergence: a diverged run raises ``fjm.DivergedError`` whose ``.result`` holds
        the samples computed up to then (False: return the result, ``result.ok`` is False).
    controller: a Python object run in fjm's loop instead of the scenario's ``[controller]``
        (docs/python.md, "Your own controller"): ``compute(t, x, x_des, xdot_des) -> u``
        once per control sample; with ``internal_names``, ``compute(t, x, x_des, xdot_des,
        z) -> (u, zdot)`` and an optional ``init_internal(t0, x0, x_des, xdot_des) -> z0``;
        ``name`` names it. The loop then holds the GIL. An exception it raises stops the
        run and is re-raised.

    Raises ``fjm.ScenarioError`` (bad scenario, robot or drive file; the message names the
    key), ``fjm.PrecheckError`` (design refused), ``fjm.DivergedError``. The run itself
    releases the GIL. Ctrl-C (SIGINT) stops it at the next control sample and raises
    ``KeyboardInterrupt`` whose ``.result`` holds the samples computed up to then (its
    ``summary["status"]`` is ``"interrupted"``).
    """
    data = _run(
        scenario,
        dict(overrides) if overrides else None,
        out=None if out is None else os.fspath(out),
        plots=plots,
        force=force,
        base_dir=None if base_dir is None else os.fspath(base_dir),
        controller=controller,
    )
    result = RunResult(data)
    if result.summary.get("status") == "interrupted":
        err = KeyboardInterrupt(
            f"{result.summary['name']}: interrupted at t = {result.summary['metrics']['duration']} s; "
            "the samples computed up to then are in .result"
        )
        err.result = result
        raise err
    if not result.ok and raise_on_divergence:
        err = DivergedError(f"{result.summary['name']}: {result.error}")
        err.result = result
        raise err
    return result


def sweep(
    scenario: Union[str, os.PathLike, Mapping[str, Any]],
    params: Mapping[str, Any],
    *,
    samples: Optional[int] = None,
    seed: int = 0,
    force: bool = False,
    base_dir: Optional[Union[str, os.PathLike]] = None,
) -> Dict[str, Any]:
    """Runs a parameter sweep in parallel, as ``fjm sweep``, and returns its table.

    params: ``{"dotted.path": [v1, v2, ...]}`` for a grid (the Cartesian product), or with
        ``samples=N`` a Monte Carlo draw of N runs where ``(lo, hi)`` tuples are uniform ranges
        (``seed`` makes it reproducible).

    Returns the columns of the sweep CSV (``index``, one per parameter, ``status``, ``error``,
    the metrics), name → numpy array (floats where every entry is a number or empty, else
    strings); ``pandas.DataFrame(table)`` makes a data frame. Raises ``fjm.ScenarioError``
    (``fjm.PrecheckError`` is not used here: a refused point raises ``ScenarioError`` naming it
    unless ``force=True``).

    The sweep releases the GIL and honours Ctrl-C: SIGINT stops the runs in progress at their
    next control sample, starts no more, and raises ``KeyboardInterrupt`` whose ``.result`` is
    the table of the rows computed (the stopped runs with status ``interrupted`` and their
    metrics up to then; points not started have no row).
    """
    header, rows, interrupted = _sweep(
        scenario,
        dict(params),
        samples=samples,
        seed=seed,
        force=force,
        base_dir=None if base_dir is None else os.fspath(base_dir),
    )
    table: Dict[str, Any] = {}
    for j, name in enumerate(header):
        col = [r[j] for r in rows]
        try:
            table[name] = np.array([float(v) if v != "" else np.nan for v in col], dtype=float)
        except ValueError:
            table[name] = np.array(col, dtype=object)
    if interrupted:
        err = KeyboardInterrupt(
            f"sweep interrupted after {len(rows)} of its runs had started; their rows (status "
            "'interrupted' for the runs stopped) are in .result"
        )
        err.result = table
        raise err
    return table
