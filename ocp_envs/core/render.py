"""The ``rgb_array`` frames of the generic env: a plot of the episode so far.

Like the frames of Gymnasium's classic-control envs, a frame is a ``uint8`` array of shape
``(height, width, 3)``; it shows one panel per state (with the task's reference on the state it
tracks, dashed) and one per control (piecewise constant), against time over the whole horizon.
Matplotlib draws it off screen on its own ``Figure`` with the Agg canvas: no window, and the
global ``pyplot`` backend is left alone.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from ocp_envs.core.model import Variable

WIDTH, HEIGHT = 640, 480
"""Frame size [pixels]."""


def _label(v: Variable) -> str:
    return f"{v.name} [{v.unit}]" if v.unit and v.unit != "1" else v.name


class EpisodePlot:
    """A figure of one episode, redrawn for each frame (the figure is built once).

    A frame depends on the trajectory only: the time axis spans the horizon, a control panel its
    bounds (when finite), a state or reference panel the values shown (5 % margins).

    Args:
        title: the figure's title (the model's name).
        states, controls, references: the model's states and controls and the task's reference
            signals; a reference named ``<state>_ref`` (or ``<state>_target``) is drawn on that
            state's panel, any other on a panel of its own.
        horizon: the end of the time axis; ``time_unit`` its unit.
    """

    def __init__(
        self,
        title: str,
        states: Sequence[Variable],
        controls: Sequence[Variable],
        references: Sequence[Variable],
        horizon: float,
        time_unit: str,
        width: int = WIDTH,
        height: int = HEIGHT,
    ):
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure

        names = [v.name for v in states]
        ref_panel = []
        extra = []
        for j, r in enumerate(references):
            base = r.name.removesuffix("_ref").removesuffix("_target")
            if base != r.name and base in names:
                ref_panel.append(names.index(base))
            else:
                ref_panel.append(len(states) + len(extra))
                extra.append(j)
        panels = [_label(v) for v in states] + [_label(references[j]) for j in extra]
        n_x_panels = len(panels)
        panels += [_label(v) for v in controls]
        cols = 1 if len(panels) <= 3 else 2
        rows = math.ceil(len(panels) / cols)

        self.figure = Figure(figsize=(width / 100, height / 100), dpi=100)
        self.canvas = FigureCanvasAgg(self.figure)
        axes = self.figure.subplots(rows, cols, sharex=True, squeeze=False).T.ravel()
        for ax in axes[len(panels) :]:
            ax.set_visible(False)
        self.axes = list(axes[: len(panels)])
        for ax, label in zip(self.axes, panels, strict=True):
            ax.set_ylabel(label, fontsize=7)
            ax.tick_params(labelsize=6)
            ax.set_xlim(0.0, horizon)
            ax.grid(alpha=0.3)
        for c in range(cols):  # the bottom panel of each column carries the time axis
            col = [ax for i, ax in enumerate(self.axes) if i // rows == c]
            if col:
                col[-1].set_xlabel(f"t [{time_unit}]", fontsize=7)
                col[-1].xaxis.set_tick_params(labelbottom=True)
        self.figure.suptitle(title, fontsize=8)
        self.figure.subplots_adjust(
            left=0.1, right=0.98, bottom=0.09, top=0.93, wspace=0.3, hspace=0.25
        )
        self._x_lines = [ax.plot([], [], lw=1.2)[0] for ax in self.axes[: len(states)]]
        self._r_lines = [self.axes[p].plot([], [], "--", lw=1.0, color="k")[0] for p in ref_panel]
        self._u_lines = [
            ax.plot([], [], lw=1.2, drawstyle="steps-post", color="C3")[0]
            for ax in self.axes[n_x_panels:]
        ]
        for ax, v in zip(self.axes[n_x_panels:], controls, strict=True):
            if math.isfinite(v.lower) and math.isfinite(v.upper) and v.lower < v.upper:
                m = 0.05 * (v.upper - v.lower)
                ax.set_ylim(v.lower - m, v.upper + m)
        # the lines of each state or reference panel, whose values set its limits
        self._panel_lines = [[] for _ in range(n_x_panels)]
        for i, line in enumerate(self._x_lines):
            self._panel_lines[i].append(line)
        for p, line in zip(ref_panel, self._r_lines, strict=True):
            self._panel_lines[p].append(line)

    def frame(self, t: np.ndarray, x: np.ndarray, u: np.ndarray, r: np.ndarray) -> np.ndarray:
        """The frame of the trajectory ``x`` (rows at the times ``t``), the controls ``u`` (row
        ``k`` held on ``[t_k, t_{k+1}]``) and references ``r`` (rows at ``t``)."""
        for i, line in enumerate(self._x_lines):
            line.set_data(t, x[:, i])
        for j, line in enumerate(self._r_lines):
            line.set_data(t, r[:, j])
        n = len(u)
        for i, line in enumerate(self._u_lines):  # repeat the last value to its interval's end
            line.set_data(t[: n + 1], np.append(u[:, i], u[-1, i])) if n else line.set_data([], [])
        for ax, lines in zip(self.axes, self._panel_lines, strict=False):
            values = np.concatenate([np.asarray(line.get_ydata(), dtype=float) for line in lines])
            values = values[np.isfinite(values)]
            lo, hi = (float(values.min()), float(values.max())) if values.size else (0.0, 1.0)
            m = 0.05 * (hi - lo) if hi > lo else max(0.05 * abs(lo), 1e-6)
            ax.set_ylim(lo - m, hi + m)
        self.canvas.draw()
        return np.asarray(self.canvas.buffer_rgba())[:, :, :3].copy()
