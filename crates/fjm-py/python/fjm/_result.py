"""The result of ``fjm.run``: numpy arrays, the summary, pandas and MATLAB export."""

from __future__ import annotations

import json
import os
import re
from typing import Any, Dict, List, Optional, Union

import numpy as np

from ._fjm import RunData

PathLike = Union[str, os.PathLike]


class RunResult:
    """One closed-loop run: every control sample as numpy arrays, and its summary.

    Arrays have one row per control sample (N rows): ``t`` (N,), ``x`` and ``x_des`` (N, 4n)
    in the order [q, θm, q̇, θ̇m], their blocks ``q``, ``theta_m``, ``dq``, ``dtheta_m`` (and
    ``*_des``), the applied input ``u`` (N, n), the sliding variables ``s``, the controller's
    ``diagnostics`` and internal states ``z`` (adaptive estimates ``alpha_hat``, ``beta_hat``
    for RAFSMC: ``estimates``). ``summary`` is the dict of summary.json.
    """

    def __init__(self, data: RunData) -> None:
        self._data = data
        self._summary: Optional[Dict[str, Any]] = None
        self._cache: Dict[str, np.ndarray] = {}

    def _get(self, name: str) -> np.ndarray:
        if name not in self._cache:
            a = getattr(self._data, name)
            a.flags.writeable = False
            self._cache[name] = a
        return self._cache[name]

    # --- identity -------------------------------------------------------------------------
    @property
    def ok(self) -> bool:
        """True unless the run diverged."""
        return self._data.ok

    @property
    def error(self) -> Optional[str]:
        """Why the run diverged (None when ok)."""
        return self._data.error

    @property
    def summary(self) -> Dict[str, Any]:
        """summary.json as a dict (metrics, clock, robot, the scenario with defaults, …)."""
        if self._summary is None:
            self._summary = json.loads(self._data.summary_json)
        return self._summary

    @property
    def controller(self) -> str:
        return self._data.controller

    @property
    def joint_names(self) -> List[str]:
        return self._data.joint_names

    @property
    def n(self) -> int:
        return len(self._data.joint_names)

    @property
    def state_names(self) -> List[str]:
        return self._data.state_names

    @property
    def diagnostic_names(self) -> List[str]:
        return self._data.diagnostic_names

    @property
    def internal_names(self) -> List[str]:
        return self._data.internal_names

    @property
    def warnings(self) -> List[str]:
        return self._data.warnings

    # --- arrays ---------------------------------------------------------------------------
    @property
    def t(self) -> np.ndarray:
        return self._get("t")

    @property
    def x(self) -> np.ndarray:
        return self._get("x")

    @property
    def x_des(self) -> np.ndarray:
        return self._get("x_des")

    @property
    def u(self) -> np.ndarray:
        return self._get("u")

    @property
    def diagnostics(self) -> np.ndarray:
        return self._get("diagnostics")

    @property
    def z(self) -> np.ndarray:
        return self._get("z")

    def _block(self, a: np.ndarray, k: int) -> np.ndarray:
        n = self.n
        return a[:, k * n : (k + 1) * n]

    q = property(lambda self: self._block(self.x, 0), doc="Link positions (N, n).")
    theta_m = property(lambda self: self._block(self.x, 1), doc="Motor positions (N, n).")
    dq = property(lambda self: self._block(self.x, 2), doc="Link velocities (N, n).")
    dtheta_m = property(lambda self: self._block(self.x, 3), doc="Motor velocities (N, n).")
    q_des = property(lambda self: self._block(self.x_des, 0), doc="Reference link positions (N, n).")
    theta_m_des = property(lambda self: self._block(self.x_des, 1), doc="Reference motor positions (N, n).")
    dq_des = property(lambda self: self._block(self.x_des, 2), doc="Reference link velocities (N, n).")
    dtheta_m_des = property(lambda self: self._block(self.x_des, 3), doc="Reference motor velocities (N, n).")

    @property
    def s(self) -> np.ndarray:
        """Sliding variables s_i (N, m); (N, 0) for controllers without them."""
        return self.diagnostics[:, self._data.sliding_indices]

    @property
    def estimates(self) -> Dict[str, np.ndarray]:
        """Named internal states that are not surface integrals (``alpha_hat``, ``beta_hat``, …)."""
        return {k: self.z[:, i] for i, k in enumerate(self.internal_names) if not re.fullmatch(r"z_\d+", k)}

    def columns(self) -> Dict[str, np.ndarray]:
        """Every column of trajectory.csv (all samples, undecimated), name → (N,) array."""
        blocks = [self.t[:, None], self.x, self.x_des, self.u, self.diagnostics, self.z]
        table = np.hstack(blocks) if len(self.t) else np.zeros((0, len(self._data.header)))
        return {name: table[:, i] for i, name in enumerate(self._data.header)}

    # --- export ---------------------------------------------------------------------------
    def to_pandas(self):
        """The columns of trajectory.csv as a pandas DataFrame indexed by ``t`` (needs pandas)."""
        try:
            import pandas as pd
        except ImportError as e:  # pragma: no cover - depends on the environment
            raise ImportError("to_pandas() needs pandas: pip install pandas") from e
        cols = self.columns()
        t = cols.pop("t")
        return pd.DataFrame(cols, index=pd.Index(t, name="t"))

    def save(self, dir: PathLike, *, plots: bool = False, mat: bool = False) -> List[str]:
        """Writes trajectory.csv and summary.json (and the plots; results.mat with ``mat=True``)
        as ``fjm run`` (``--mat``) does: the samples ``[output] decimate`` keeps."""
        return [os.fspath(p) for p in self._data.save(os.fspath(dir), plots=plots, mat=mat)]

    def save_mat(self, path: PathLike, *, decimate: int = 1) -> str:
        """Writes a MATLAB file (MAT level 5, uncompressed) with the writer ``fjm run --mat`` uses.

        Every sample by default (``decimate=k``: every k-th and the last, as trajectory.csv).
        Variables: ``t``, the blocks ``q``, ``theta_m``, ``dq``, ``dtheta_m`` and their
        ``*_des``, ``u``, ``s``, ``z`` (one row per sample), ``joint_names`` (cell),
        ``summary`` (struct of summary.json; JSON null becomes []), and every trajectory.csv
        column by name (characters other than letters, digits and ``_`` become ``_``). Load
        with ``load(path)`` in MATLAB or ``scipy.io.loadmat``; no scipy needed to write it.
        """
        return os.fspath(self._data.save_mat(os.fspath(path), decimate=decimate))

    def __repr__(self) -> str:
        status = "ok" if self.ok else f"diverged: {self.error}"
        return f"fjm.RunResult({self.summary['name']!r}, {self.controller}, {len(self.t)} samples, {status})"
