"""The terminal table of a scenario run, laid out like the paper's Tables III and IV.

The first block is the paper's (e and mse per joint, in units of 1e-3 rad and 1e-3
rad^2); the second adds mean |e| and max |e| (1e-3 rad), RMS torque (N.m), the
chattering measure (total variation of tau per second, N.m/s) and the path error (mm).
"""

from __future__ import annotations

from typing import Any, Mapping

__all__ = ["format_table"]


def _rows(joints: list[str]) -> list[tuple[str, str, str, float]]:
    """(label, joint or "path", metric, scale) of every row."""
    rows = []
    for j in joints:
        rows += [(f"e_{j} (1e-3 rad)", j, "e", 1e3), (f"mse_{j} (1e-3 rad^2)", j, "mse", 1e3)]
    rows.append(("", "", "", 0.0))
    for j in joints:
        rows += [
            (f"mean |e_{j}| (1e-3 rad)", j, "mean_abs_e", 1e3),
            (f"max |e_{j}| (1e-3 rad)", j, "max_abs_e", 1e3),
            (f"rms tau_{j} (N.m)", j, "rms_tau", 1.0),
            (f"chattering tau_{j} (N.m/s)", j, "chattering", 1.0),
        ]
    rows += [("rms path error (mm)", "path", "rms_path_error", 1e3),
             ("max path error (mm)", "path", "max_path_error", 1e3)]
    return rows


def _fmt(v: float) -> str:
    if v == 0:
        return "0"
    a = abs(v)
    if a >= 1e5 or a < 1e-3:
        return f"{v:.3e}"
    return f"{v:.4g}" if a >= 100 else f"{v:.4f}"


def format_table(document: Mapping[str, Any], title: str = "") -> str:
    """The table of a metrics document (:func:`cosim.report.metrics.metrics_document`)."""
    variants = document["variants"]
    names = list(variants)
    joints: list[str] = []
    for v in variants.values():
        for j in v.get("joints", {}):
            if j not in joints:
                joints.append(j)
    has_path = any("path" in v for v in variants.values())
    header = ["Symbol"] + [variants[n]["label"] for n in names]
    body = []
    for label, joint, metric, scale in _rows(joints):
        if not label:
            body.append(None)
            continue
        if joint == "path" and not has_path:
            continue
        cells = [label]
        for n in names:
            v = variants[n]
            src = v.get("path", {}) if joint == "path" else v.get("joints", {}).get(joint, {})
            cells.append(_fmt(src[metric] * scale) if metric in src else "-")
        body.append(cells)
    notes = [f"{variants[n]['label']}: stopped at t = {variants[n]['end_time']:.6g} s ({variants[n].get('failure', '')})"
             for n in names if not variants[n].get("completed", True)]
    widths = [max(len(r[i]) for r in [header] + [b for b in body if b]) for i in range(len(header))]

    def line(cells):
        return "  ".join(
            c.ljust(widths[0]) if i == 0 else c.rjust(widths[i]) for i, c in enumerate(cells)
        ).rstrip()

    rule = "-" * len(line(header))
    out = []
    if title:
        out.append(title)
    out += [rule, line(header), rule]
    out += [rule if b is None else line(b) for b in body]
    out.append(rule)
    out += [f"incomplete: {n}" for n in notes]
    return "\n".join(out) + "\n"
