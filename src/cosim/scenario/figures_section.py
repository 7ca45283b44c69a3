"""Reading the ``figures:`` section of a scenario file (drawn by :mod:`cosim.report.figures`).

::

    figures:                        # default: one figure per unit of what is recorded
      errors:
        title: tracking error
        layout: rows                # overlay (default) | rows | columns: one per variant
        zoom: [[0, 0.5], [3.9, 4.4]]        # time windows (s), extra columns
        events: [disturbance.t_on, 2.5]     # vertical markers: unit.parameter or s
        variants: [cmac_sd, rbf, pd]        # shown (default: every variant run)
        styles:                             # per variant; default: a switching curve
          cmac_smc: {order: -1, alpha: 0.4, width: 0.6, style: solid}   # first, thin, translucent
        panels:
          - signals: [reference.q1_ref - plant.q1]   # one expression or a list
            reference: [reference.q1_ref]            # drawn once, dashed
            ylabel: "A: e (mrad)"
            title: joint A
            unit: mrad              # converted from the signal's unit; or scale: 1e3
            baseline: pd            # every other variant minus pd
            limits: [declared, controller.tau_max, -controller.tau_max, 0.5]
          - {signals: [controller.ds1], optional: true}  # only the variants that record it
      path: {xy: {x: plant.x, y: plant.y, x_ref: reference.x_ref, y_ref: reference.y_ref,
                  unit: mm, xlabel: x (mm), ylabel: y (mm)}}

``limits`` (default ``[declared]``: the plotted variable's declared min/max) and events
given as parameters take the value each variant ran with; numbers are in the signal's
unit (limits) or seconds (events). Every key is checked here, with file and line.
"""

from __future__ import annotations

import yaml

from cosim.scenario.located import NodeReader
from cosim.scenario.schema import LAYOUTS, LINE_STYLES, FigureSpec, PanelSpec, TraceStyle, XYSpec, parse_endpoint
from cosim.scenario.metrics_section import parse_expression_node as _expression

__all__ = ["parse_figures", "FIGURE_KEYS", "PANEL_KEYS", "XY_KEYS", "STYLE_KEYS"]

FIGURE_KEYS = ("title", "panels", "xy", "layout", "zoom", "events", "styles", "variants")
PANEL_KEYS = ("signals", "reference", "ylabel", "title", "unit", "scale", "baseline", "limits", "optional")
XY_KEYS = ("x", "y", "x_ref", "y_ref", "scale", "xlabel", "ylabel", "unit")
STYLE_KEYS = ("order", "alpha", "width", "style")


def _expressions(r: NodeReader, node: yaml.Node, key: str) -> tuple:
    if isinstance(node, yaml.SequenceNode):
        return tuple(_expression(r, n, f"{key}[{i}]") for i, n in enumerate(node.value))
    return (_expression(r, node, key),)


def _number_or_parameter(r: NodeReader, node: yaml.Node, key: str, extra: tuple[str, ...] = (),
                         negative: bool = False) -> float | str | None:
    """A number, or ``unit.parameter`` (``-unit.parameter`` where ``negative``), or one
    of the words ``extra``."""
    if r.is_number(node):
        return r.number(node, key)
    v = r.value(node) if isinstance(node, yaml.ScalarNode) else None
    if isinstance(v, str):
        name = v[1:] if negative and v.startswith("-") else v
        if v in extra or parse_endpoint(name) is not None:
            return v
    words = " or ".join(("a number", "unit.parameter", *(("-unit.parameter",) if negative else ()),
                         *(repr(w) for w in extra)))
    r.problem(node, key, f"expected {words}, got {r.kind(node)}")
    return None


def _variant(r: NodeReader, node: yaml.Node, key: str, variants: tuple[str, ...]) -> str | None:
    name = r.string(node, key)
    if name is not None and variants and name not in variants:
        r.problem(node, key, f"no variant {name!r}; variants: {', '.join(variants)}")
        return None
    return name


def _panel(r: NodeReader, node: yaml.Node, key: str, variants: tuple[str, ...]) -> PanelSpec | None:
    m = r.mapping(node, key, PANEL_KEYS, ("signals",))
    if m is None or "signals" not in m:
        return None
    sig = _expressions(r, m["signals"][1], f"{key}.signals")
    ref = _expressions(r, m["reference"][1], f"{key}.reference") if "reference" in m else ()
    ylabel = r.string(m["ylabel"][1], f"{key}.ylabel") if "ylabel" in m else ""
    title = r.string(m["title"][1], f"{key}.title") if "title" in m else ""
    unit = r.unit(m["unit"][1], f"{key}.unit", known_dimension=True) if "unit" in m else None
    scale = r.number(m["scale"][1], f"{key}.scale", True) if "scale" in m else 1.0
    baseline = _variant(r, m["baseline"][1], f"{key}.baseline", variants) if "baseline" in m else None
    limits: tuple = ("declared",)
    ok = True
    optional = False
    if "optional" in m:
        v = r.value(m["optional"][1]) if isinstance(m["optional"][1], yaml.ScalarNode) else None
        if not isinstance(v, bool):
            r.problem(m["optional"][1], f"{key}.optional", f"expected true or false, got {r.kind(m['optional'][1])}")
            ok = False
        optional = bool(v)
    if "limits" in m:
        items = r.sequence(m["limits"][1], f"{key}.limits")
        limits = tuple(_number_or_parameter(r, n, f"{key}.limits[{i}]", ("declared",), True)
                       for i, n in enumerate(items or []))
        ok = items is not None and None not in limits
    if "unit" in m and "scale" in m:
        r.problem(m["scale"][0], f"{key}.scale", "give unit or scale, not both")
        ok = False
    if "baseline" in m and "reference" in m:
        r.problem(m["reference"][0], f"{key}.reference",
                  "a panel of differences from a baseline has no reference; drop reference or baseline")
        ok = False
    if not ok or None in sig or None in ref or None in (ylabel, title, scale) \
            or ("unit" in m and unit is None) or ("baseline" in m and baseline is None):
        return None
    return PanelSpec(sig, ref, ylabel, unit, scale, baseline, limits, title, r.where(node, key), optional)


def _xy(r: NodeReader, node: yaml.Node, key: str) -> XYSpec | None:
    m = r.mapping(node, key, XY_KEYS, ("x", "y"))
    if m is None or "x" not in m or "y" not in m:
        return None
    ex = {k: _expression(r, m[k][1], f"{key}.{k}") for k in ("x", "y", "x_ref", "y_ref") if k in m}
    scale = r.number(m["scale"][1], f"{key}.scale", True) if "scale" in m else 1.0
    unit = r.unit(m["unit"][1], f"{key}.unit", known_dimension=True) if "unit" in m else None
    labels = [r.string(m[k][1], f"{key}.{k}") if k in m else "" for k in ("xlabel", "ylabel")]
    ok = True
    if ("x_ref" in ex) != ("y_ref" in ex):
        r.problem(node, key, "give both x_ref and y_ref, or neither")
        ok = False
    if "unit" in m and "scale" in m:
        r.problem(m["scale"][0], f"{key}.scale", "give unit or scale, not both")
        ok = False
    if not ok or None in ex.values() or scale is None or None in labels or ("unit" in m and unit is None):
        return None
    return XYSpec(ex["x"], ex["y"], ex.get("x_ref"), ex.get("y_ref"), scale, *labels, unit=unit)


def _zoom(r: NodeReader, node: yaml.Node, key: str) -> tuple[tuple[float, float], ...] | None:
    out = []
    for i, item in enumerate(r.sequence(node, key) or []):
        window = r.window(item, f"{key}[{i}]")
        if window is None:
            return None
        out.append(window)
    return tuple(out) if isinstance(node, yaml.SequenceNode) or out else ()


def _styles(r: NodeReader, node: yaml.Node, key: str, variants: tuple[str, ...]) -> tuple[TraceStyle, ...] | None:
    out = []
    ok = True
    for name, (knode, vnode) in (r.mapping(node, key) or {}).items():
        k = f"{key}.{name}"
        if variants and name not in variants:
            r.problem(knode, k, f"no variant {name!r}; variants: {', '.join(variants)}")
            ok = False
            continue
        m = r.mapping(vnode, k, STYLE_KEYS)
        if m is None:
            ok = False
            continue
        order = alpha = width = style = None
        if "order" in m:
            v = r.value(m["order"][1]) if isinstance(m["order"][1], yaml.ScalarNode) else None
            if isinstance(v, bool) or not isinstance(v, int):
                r.problem(m["order"][1], f"{k}.order", f"expected a whole number, got {r.kind(m['order'][1])}")
                ok = False
            else:
                order = v
        if "alpha" in m:
            alpha = r.number(m["alpha"][1], f"{k}.alpha", True)
            if alpha is not None and alpha > 1:
                r.problem(m["alpha"][1], f"{k}.alpha", f"must be in (0, 1], got {alpha!r}")
                alpha = None
            ok = ok and alpha is not None
        if "width" in m:
            width = r.number(m["width"][1], f"{k}.width", True)
            ok = ok and width is not None
        if "style" in m:
            style = r.string(m["style"][1], f"{k}.style", LINE_STYLES)
            ok = ok and style is not None
        out.append(TraceStyle(name, order, alpha, width, style))
    return tuple(out) if ok else None


def _figure(r: NodeReader, name: str, knode: yaml.Node, vnode: yaml.Node,
            variants: tuple[str, ...]) -> FigureSpec | None:
    key = f"figures.{name}"
    if not name.isidentifier():
        r.problem(knode, key, f"figure names must be identifiers, got {name!r}")
        return None
    m = r.mapping(vnode, key, FIGURE_KEYS)
    if m is None:
        return None
    if ("panels" in m) == ("xy" in m):
        r.problem(vnode, key, "give exactly one of 'panels' (time plots) or 'xy' (a path)")
        return None
    title = r.string(m["title"][1], f"{key}.title") if "title" in m else ""
    layout = r.string(m["layout"][1], f"{key}.layout", LAYOUTS) if "layout" in m else "overlay"
    zoom = _zoom(r, m["zoom"][1], f"{key}.zoom") if "zoom" in m else ()
    events: tuple | None = ()
    if "events" in m:
        items = r.sequence(m["events"][1], f"{key}.events")
        events = tuple(_number_or_parameter(r, n, f"{key}.events[{i}]") for i, n in enumerate(items or []))
        events = None if items is None or None in events else events
    styles = _styles(r, m["styles"][1], f"{key}.styles", variants) if "styles" in m else ()
    shown: tuple | None = ()
    if "variants" in m:
        items = r.sequence(m["variants"][1], f"{key}.variants")
        shown = tuple(_variant(r, n, f"{key}.variants[{i}]", variants) for i, n in enumerate(items or []))
        shown = None if items is None or None in shown else shown
    ok = None not in (title, layout, zoom, events, styles, shown)
    if zoom and "xy" in m:
        r.problem(m["zoom"][0], f"{key}.zoom", "zoom windows are times; an xy figure has none")
        ok = False
    elif zoom and layout == "columns":
        r.problem(m["zoom"][0], f"{key}.zoom",
                  "zoom windows are extra columns; with layout: columns use layout: rows")
        ok = False
    if events and "xy" in m:
        r.problem(m["events"][0], f"{key}.events", "events are times; an xy figure has no time axis")
        ok = False
    panels: list[PanelSpec] = []
    xy = None
    if "panels" in m:
        items = r.sequence(m["panels"][1], f"{key}.panels")
        if not items:
            if items is not None:
                r.problem(m["panels"][1], f"{key}.panels", "no panels")
            return None
        for i, pnode in enumerate(items):
            p = _panel(r, pnode, f"{key}.panels[{i}]", variants)
            ok = ok and p is not None
            if p is not None:
                panels.append(p)
    else:
        xy = _xy(r, m["xy"][1], f"{key}.xy")
        ok = ok and xy is not None
    if not ok:
        return None
    return FigureSpec(name, title, tuple(panels), xy, r.where(knode, key), layout, zoom, events, styles, shown)


def parse_figures(r: NodeReader, node: yaml.Node, variants: tuple[str, ...] = ()) -> tuple[FigureSpec, ...]:
    """The figures of the section at ``node``; problems are filed in ``r``. ``variants``:
    the scenario's variant names (a baseline or style must name one; empty: unchecked)."""
    out = []
    for name, (knode, vnode) in (r.mapping(node, "figures") or {}).items():
        f = _figure(r, name, knode, vnode, variants)
        if f is not None:
            out.append(f)
    return tuple(out)
