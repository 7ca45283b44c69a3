"""Hand-made plots of the figure contract (``cosim.report.plot_data``'s classes), so the
renderer is tested apart from what a scenario's figures compute."""

from __future__ import annotations

import numpy as np

from cosim.report.plot_data import Axes, Line, Plot, Trace

__all__ = ["Axes", "Line", "Plot", "Trace", "time_plot", "path_plot"]


def time_plot(name: str = "errors", n: int = 10001) -> Plot:
    """Two panels over 10 s: two controllers' errors and a torque with its limit."""
    t = np.linspace(0.0, 10.0, n)
    e1 = Axes("joint A error", "t (s)", "e_A (mrad)",
              (Trace("PD", t, np.sin(3 * t)), Trace("CMAC <sd>", t, np.sin(3 * t) + 0.05, style="dashed", order=1)),
              (Line(4.0, "disturbance on"),))
    e2 = Axes("torque", "t (s)", "tau (N.m)",
              (Trace("PD", t, 0.5 * np.sign(np.sin(40 * t))), Trace("CMAC <sd>", t, 0.2 * np.cos(t), alpha=0.7)),
              (Line(0.6, "limit", "y"),))
    return Plot(name, "Errors & torques", ((e1,), (e2,)))


def path_plot() -> Plot:
    a = np.linspace(0, 2 * np.pi, 500)
    ax = Axes("tip path", "x (mm)", "y (mm)", (Trace("reference", 20 * np.cos(a), 20 * np.sin(a), style="dashed",
                                                     color="#000000"), Trace("PD", 20.3 * np.cos(a), 20.1 * np.sin(a))),
              equal_aspect=True)
    return Plot("path", "Path", ((ax,),))
