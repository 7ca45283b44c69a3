"""Plot objects with exactly the field names of the figure contract
(``cosim.report.plot_data``), made by hand so the renderer is tested on its own."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Trace:
    label: str
    x: object
    y: object
    style: str = "solid"
    color: str | None = None
    width: float = 1.0
    alpha: float = 1.0
    order: int = 0


@dataclass(frozen=True)
class Line:
    value: float
    label: str
    axis: str = "x"


@dataclass(frozen=True)
class Axes:
    title: str
    xlabel: str
    ylabel: str
    traces: tuple
    lines: tuple = ()
    xlim: tuple | None = None
    equal_aspect: bool = False


@dataclass(frozen=True)
class Plot:
    name: str
    title: str
    axes: tuple  # rows of columns of Axes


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
