"""Signal baselines of ``cosim regress``: which signals, how they are stored, the check.

Which signals: a scenario's ``regress:`` section, else its ``record:`` list, else every
recorded signal::

    regress:
      signals:                                  # names, or name: {abs, rel, time}
        - plant.q1
        - controller.tau1: {abs: 1.0e-3, time: 0.005}
      every: 10                                 # keep every 10th point (default 10)

A signal's tolerance is its unit's default (:data:`cosim.signals.tube.UNIT_TOLERANCES`)
with the keys given here replacing those.

How stored: ``BASELINES/NAME.signals.parquet`` beside ``NAME.json`` (which names it in
its ``"signals"`` key): columns ``time [s]`` and ``VARIANT/SIGNAL [unit]``, float64,
zstd with byte-stream-split encoding, only the selected signals and only every
``every``-th point (and the last): a variant that stopped early has NaN after its end.
The check compares a run at those stored times (its own samples there when the grids
agree, else linear interpolation), so decimation thins the comparison, never the
baseline's accuracy at the points kept.

The check: :func:`cosim.signals.tube.check_tube` per variant and signal, one
:class:`~cosim.regression.CheckedItem` each (kind ``signal``).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Mapping, Sequence

import numpy as np

from cosim.errors import CosimError
from cosim.signals.tube import Tolerance, TubeError, TubeResult, check_tube, default_tolerance

__all__ = ["SignalSelection", "SignalBaseline", "SignalBaselineError", "DEFAULT_EVERY", "load_selection",
           "signal_baseline_path", "baseline_from_runs", "write_signal_baseline", "load_signal_baseline",
           "check_signals", "changes"]

#: points kept by default: every 10th (10 ms at the project's 1 ms step)
DEFAULT_EVERY = 10
_KEYS = ("signals", "every")
_TOL_KEYS = ("abs", "rel", "time")


class SignalBaselineError(CosimError, ValueError):
    """A malformed signal baseline or ``regress:`` section (the message names file and key)."""


@dataclass(frozen=True)
class SignalSelection:
    """The signals to compare (None: every recorded one) with their tolerance overrides
    (``{name: {"abs": ..}}``) and the decimation ``every``."""

    signals: tuple[str, ...] | None = None
    overrides: Mapping[str, Mapping[str, float]] = field(default_factory=dict)
    every: int = DEFAULT_EVERY

    def tolerance(self, name: str, unit: str) -> Tolerance:
        """The unit's default with this selection's overrides of ``name``."""
        return default_tolerance(unit).replace(**dict(self.overrides.get(name, {})))

    def names(self, recorded: Sequence[str]) -> tuple[str, ...]:
        return tuple(recorded) if self.signals is None else self.signals


def load_selection(scenario) -> SignalSelection:
    """The :class:`SignalSelection` of a loaded scenario (its ``regress:`` section read
    from its file, else its ``record:`` list). Raises ScenarioError naming file, line, key."""
    import yaml

    from cosim.scenario.located import NodeReader, ScenarioError, compose_file

    path = Path(scenario.path)
    record = tuple(str(e) for e, _ in scenario.record) if scenario.record else None
    if path.suffix.lower() != ".yaml" and path.suffix.lower() != ".yml":
        return SignalSelection(record)
    root = compose_file(path)
    r = NodeReader(str(path))
    top = {k.value: v for k, v in getattr(root, "value", ()) if getattr(k, "value", None) == "regress"}
    if "regress" not in top:
        return SignalSelection(record)
    m = r.mapping(top["regress"], "regress", _KEYS) or {}
    signals, overrides, every = record, {}, DEFAULT_EVERY
    if "every" in m:
        v = r.value(m["every"][1])
        if isinstance(v, bool) or not isinstance(v, int) or v < 1:
            r.problem(m["every"][1], "regress.every", f"expected a whole number >= 1, got {r.kind(m['every'][1])}")
        else:
            every = v
    if "signals" in m:
        signals = []
        for i, item in enumerate(r.sequence(m["signals"][1], "regress.signals") or []):
            key = f"regress.signals[{i}]"
            if isinstance(item, yaml.MappingNode) and len(item.value) == 1:  # name: {abs, rel, time}
                knode, vnode = item.value[0]
                name = r.string(knode, key)
                tol = r.mapping(vnode, f"{key}.{name}", _TOL_KEYS)
                if name is None or tol is None:
                    continue
                values = {}
                for k, (_, node) in tol.items():
                    x = r.number(node, f"{key}.{name}.{k}")
                    if x is not None and (x < 0 or (k == "rel" and x >= 1)):
                        r.problem(node, f"{key}.{name}.{k}", f"expected {'a fraction in [0, 1)' if k == 'rel' else 'a number >= 0'}, got {x!r}")
                    elif x is not None:
                        values[k] = x
                overrides[name] = values
            else:
                name = r.string(item, key)
                if name is None:
                    continue
            if "." not in name:
                r.problem(item, key, f"expected unit.variable, got {name!r}")
            elif name in signals:
                r.problem(item, key, f"{name} is listed twice")
            else:
                signals.append(name)
        signals = tuple(signals)
    if r.problems:
        raise ScenarioError(r.problems)
    return SignalSelection(signals, overrides, every)


def signal_baseline_path(metric_baseline: Path | str) -> Path:
    """``NAME.signals.parquet`` beside the metric baseline ``NAME.json``."""
    p = Path(metric_baseline)
    return p.with_name(p.stem + ".signals.parquet")


@dataclass(frozen=True)
class SignalBaseline:
    """Stored signals: the kept ``time`` and ``values[variant][signal]`` (same length),
    ``units[signal]``, and the decimation ``every`` they were kept at."""

    time: np.ndarray
    values: Mapping[str, Mapping[str, np.ndarray]]
    units: Mapping[str, str]
    every: int
    source: str = ""


def _kept(n: int, every: int) -> np.ndarray:
    idx = np.arange(0, n, every)
    return idx if idx.size and idx[-1] == n - 1 else np.append(idx, n - 1)


def baseline_from_runs(name: str, runs: Sequence, selection: SignalSelection) -> SignalBaseline:
    """The signal baseline of ``runs`` (VariantRun s of one scenario): the longest run's
    time grid decimated by ``selection.every``; a selected signal a variant did not record
    raises naming it."""
    if not runs:
        raise SignalBaselineError(f"{name}: no variant ran: no signal baseline to write")
    longest = max(runs, key=lambda r: len(r.recording.time))
    idx = _kept(len(longest.recording.time), selection.every)
    time = np.asarray(longest.recording.time, dtype=float)[idx]
    values, units = {}, {}
    for r in runs:
        rec = r.recording
        names = selection.names(rec.names)
        missing = [s for s in names if s not in rec.names]
        if missing:
            raise SignalBaselineError(f"{name} / {r.name}: regress signal {missing[0]!r} is not recorded; "
                                      f"recorded: {', '.join(rec.names)}")
        n = len(rec.time)
        col = {}
        for s in names:
            v = np.full(len(time), np.nan)
            k = idx < n  # a run that stopped early: NaN after its end
            v[k] = np.asarray(rec.values[:, rec.names.index(s)], dtype=float)[idx[k]]
            col[s] = v
            units[s] = r.signal_units.get(s, "")
        values[r.name] = col
    return SignalBaseline(time, values, units, selection.every)


def write_signal_baseline(path: Path | str, baseline: SignalBaseline) -> Path:
    """Write ``baseline`` as Parquet (see the module docstring), whole or not at all."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    from cosim.report.arrow import float64_column
    from cosim.report.atomic import write_bytes

    cols = {"time [s]": baseline.time}
    for v, signals in baseline.values.items():
        for s, x in signals.items():
            unit = baseline.units.get(s, "")
            cols[f"{v}/{s} [{unit}]" if unit else f"{v}/{s}"] = x
    table = pa.table({k: float64_column(x) for k, x in cols.items()})
    table = table.replace_schema_metadata({"cosim.every": str(baseline.every)})
    sink = pa.BufferOutputStream()
    pq.write_table(table, sink, compression="zstd", compression_level=19, use_dictionary=False,
                   use_byte_stream_split=True, write_statistics=False)
    return write_bytes(Path(path), sink.getvalue().to_pybytes())  # a kill leaves the old file or the new one


def load_signal_baseline(path: Path | str) -> SignalBaseline:
    """The :class:`SignalBaseline` in ``path``; SignalBaselineError naming the file otherwise."""
    import pyarrow.parquet as pq

    from cosim.logs import split_header

    path = Path(path)
    if not path.is_file():
        raise SignalBaselineError(f"{path}: signal baseline not found (create it with cosim regress --update)")
    try:
        table = pq.read_table(path)
    except Exception as exc:  # pyarrow's own ArrowInvalid and OSErrors
        raise SignalBaselineError(f"{path}: not a readable Parquet file ({exc})") from None
    meta = table.schema.metadata or {}
    try:
        every = int(meta.get(b"cosim.every", b"1"))
    except ValueError:
        raise SignalBaselineError(f"{path}: metadata cosim.every is not a whole number") from None
    if not table.column_names or table.column_names[0] != "time [s]":
        raise SignalBaselineError(f"{path}: first column must be 'time [s]', got "
                                  f"{(table.column_names or ['none'])[0]!r}")
    time = np.asarray(table.column(0).to_numpy(), dtype=float)
    if len(time) < 1 or not np.all(np.isfinite(time)) or np.any(np.diff(time) <= 0):
        raise SignalBaselineError(f"{path}: column 'time [s]' is not finite and strictly increasing")
    values: dict[str, dict[str, np.ndarray]] = {}
    units: dict[str, str] = {}
    for cname in table.column_names[1:]:
        label, unit = split_header(cname)
        if "/" not in label:
            raise SignalBaselineError(f"{path}: column {cname!r}: expected VARIANT/SIGNAL [unit]")
        v, s = label.split("/", 1)
        values.setdefault(v, {})[s] = np.asarray(table.column(cname).to_numpy(zero_copy_only=False), dtype=float)
        units[s] = unit
    return SignalBaseline(time, values, units, every, str(path))


def check_signals(name: str, runs: Sequence, baseline: SignalBaseline,
                  selection: SignalSelection) -> list[tuple[object, TubeResult | None]]:
    """``(CheckedItem, TubeResult or None)`` per selected signal of every variant of the
    baseline: the run at the baseline's kept times against its tube."""
    from cosim.regression import CheckedItem

    out: list[tuple[object, TubeResult | None]] = []
    by_name = {r.name: r for r in runs}
    for vname, stored in baseline.values.items():
        run = by_name.get(vname)
        if run is None:
            continue  # the metric check names a missing variant
        rec = run.recording
        names = selection.names(tuple(stored))
        for s in names:
            where = f"{name} / {vname} / {s}"
            if s not in stored:
                out.append((CheckedItem("signal", name, vname, s, False,
                                        f"{where}: not in the signal baseline (run cosim regress --update)"), None))
                continue
            if s not in rec.names:
                out.append((CheckedItem("signal", name, vname, s, False, f"{where}: signal missing from the run"), None))
                continue
            unit = run.signal_units.get(s, baseline.units.get(s, ""))
            tol = selection.tolerance(s, unit)
            bv = stored[s]
            keep = np.isfinite(bv)
            t_run = np.asarray(rec.time, dtype=float)
            if len(t_run) == 0 or not keep.any():
                out.append((CheckedItem("signal", name, vname, s, False, f"{where}: nothing to compare"), None))
                continue
            ends = baseline.time[keep][-1] > t_run[-1] + 1e-12
            t = baseline.time[keep]
            t = t[t <= t_run[-1] + 1e-12]
            y = np.interp(t, t_run, np.asarray(rec.values[:, rec.names.index(s)], dtype=float))
            try:
                res = check_tube(s, t, y, baseline.time[keep], bv[keep], tol)
            except TubeError as exc:
                out.append((CheckedItem("signal", name, vname, s, False, f"{where}: {exc}"), None))
                continue
            values = {"abs": tol.abs, "rel": tol.rel, "time": tol.time, "max_excursion": res.max_excursion,
                      "at": res.at, "first_failure": res.first_failure, "max_error": res.max_error,
                      "max_error_at": res.max_error_at, "points": res.points, "unit": unit}
            message = res.message(f"{name} / {vname}")
            if ends and res.passed:
                message = f"{where}: the run ends at t={t_run[-1]:.6g} s, the baseline at t={t[-1]:.6g} s"
            out.append((CheckedItem("signal", name, vname, s, bool(res.passed and not ends), message, values), res))
    return out


def changes(old: SignalBaseline | None, new: SignalBaseline) -> list[str]:
    """What an update changes, one line each: variants and signals added or removed, and
    the largest change of every signal kept (at the new baseline's times)."""
    if old is None:
        n = sum(len(s) for s in new.values.values())
        return [f"new signal baseline: {n} signals of {len(new.values)} variants, {len(new.time)} points each"]
    lines = []
    for v in sorted(set(old.values) - set(new.values)):
        lines.append(f"{v}: variant removed")
    for v, signals in new.values.items():
        if v not in old.values:
            lines.append(f"{v}: variant added ({len(signals)} signals)")
            continue
        before = old.values[v]
        for s in sorted(set(before) - set(signals)):
            lines.append(f"{v} / {s}: removed")
        for s, x in signals.items():
            if s not in before:
                lines.append(f"{v} / {s}: added")
                continue
            b = before[s]
            ok = np.isfinite(b)
            prev = np.interp(new.time, old.time[ok], b[ok]) if ok.any() else np.full(len(new.time), np.nan)
            with np.errstate(invalid="ignore"):
                d = np.abs(x - prev)
            if np.any(np.isfinite(d) & (d > 0)) or np.isnan(d).any() != np.isnan(x).any():
                j = int(np.nanargmax(d)) if np.isfinite(d).any() else 0
                unit = new.units.get(s, "")
                lines.append(f"{v} / {s}: changed by up to {d[j]:.3g}{' ' + unit if unit else ''} "
                             f"(t={new.time[j]:.6g} s)")
    if len(new.time) != len(old.time) or new.every != old.every:
        lines.append(f"time: {len(old.time)} -> {len(new.time)} points (every {old.every} -> {new.every})")
    return lines

