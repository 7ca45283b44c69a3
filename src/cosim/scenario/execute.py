"""Running a scenario: every variant of the comparison set through the master.

A failed step does not stop the comparison: the variant keeps what it recorded and its
:class:`~cosim.master.unit.StepError`; the other variants still run. Before the first
step, the fused systems of all the variants are compiled together
(:func:`compile_fused`: each component once, the compilers concurrent), which a fresh
cache's first run needs and a warm one finds cached.

``sinks(variant, layout)`` (optional) gives the sinks of a variant's points once it is
assembled (:class:`RecordedLayout`: what it records, how many points): a streamed run
(``cosim run``) writes them as they come and keeps no full recording in memory.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Callable, Mapping, Sequence

from cosim.master import Recording
from cosim.master.recording import Sink
from cosim.scenario.assembly import assemble
from cosim.scenario.description import variant_of
from cosim.scenario.located import ScenarioError
from cosim.scenario.metrics_section import check_metric_units
from cosim.scenario.schema import Scenario, Variant

__all__ = ["VariantRun", "RecordedLayout", "SinkFactory", "run_variant", "run_scenario", "Interrupted",
           "compile_fused"]


@dataclass(frozen=True)
class RecordedLayout:
    """What a variant records, known once it is assembled: numeric ``names`` and
    ``text_names`` (Strings), the unit of each, and ``points`` (communication points of
    the whole run) at ``start_time + k step_size``."""

    names: tuple[str, ...]
    text_names: tuple[str, ...]
    units: Mapping[str, str]
    points: int
    start_time: float
    step_size: float


#: ``sinks(variant, layout)``: the sinks of the variant's points (None: kept in memory)
SinkFactory = Callable[[Variant, RecordedLayout], "Sequence[Sink] | None"]


@dataclass(frozen=True, eq=False)
class VariantRun:
    """One variant's recording, the backend of each unit and the wall time (s)."""

    variant: Variant
    recording: Recording
    backends: dict[str, str] = field(default_factory=dict)
    wall_time: float = 0.0
    order: tuple[str, ...] = ()
    settings: dict[str, dict[str, float]] = field(default_factory=dict)  # unit -> values set
    signal_units: dict[str, str] = field(default_factory=dict)  # recorded name -> unit

    @property
    def name(self) -> str:
        return self.variant.name

    @property
    def label(self) -> str:
        return self.variant.label

    @property
    def engine(self) -> str:
        return self.recording.engine


def run_variant(
    scenario: Scenario, variant: Variant | str, progress: Callable[[int, int], None] | None = None,
    sinks: SinkFactory | None = None, checkpointing=None, resume_from=None,
) -> VariantRun:
    """Assemble and simulate ``variant`` (a :class:`Variant` or its name); an unknown name,
    assembly problems and a metric ``unit:`` that cannot show its metric raise ScenarioError.
    ``sinks``: see the module docstring; ``checkpointing``, ``resume_from``: a run with
    checkpoints, or one resumed from its latest (:mod:`cosim.master.checkpoint`)."""
    t0 = time.perf_counter()
    variant = variant_of(scenario, variant)
    a = assemble(scenario, variant)
    check_metric_units(scenario.metrics, a.signal_units())  # a metric's unit: refused before any step
    chosen = None
    if sinks is not None:
        exp, sch = a.experiment, a.schedule
        layout = RecordedLayout(tuple(sch.record_names), tuple(sch.text_record_names), a.signal_units(),
                                exp.n_steps + 1, exp.start_time, exp.step_size)
        try:
            chosen = sinks(variant, layout)
        except BaseException:
            a.close()
            raise
    rec = a.simulate(progress, None if chosen is None else list(chosen), checkpointing, resume_from)
    settings = {u.name: v for u, v in zip(a.units, a.settings())}
    return VariantRun(variant, rec, a.backends, time.perf_counter() - t0,
                      a.schedule.order_names(), settings, a.signal_units())


def compile_fused(scenario: Scenario, variants) -> None:
    """Compile the fused systems of ``variants`` (of ``scenario``) into the cache at once
    (:class:`cosim.master.engines.fused.Preparation`: a variant's components compile
    while the next one is described). A variant that does not describe cleanly or runs
    on another engine is left to its run, which reports it; the runs reuse the systems
    built here (:func:`~cosim.master.engines.fused.system_of`)."""
    from cosim.errors import CosimError
    from cosim.master.engines.fused import Preparation, system_of
    from cosim.scenario.description import describe
    from cosim.toolchain import have_c_compiler

    if not have_c_compiler():
        return
    prep = Preparation()
    try:
        for v in variants:
            try:
                d = describe(scenario, v)
                comps = [u.component for u in d.units]
                if d.problems or d.engine is None or d.engine.name != "fused" or None in comps:
                    continue
                prep.add(system_of(comps, d.schedule, d.experiment, d.initial_links))
            except CosimError:
                continue
    except BaseException:  # Ctrl-C: the compilers running are waited for, the rest dropped
        prep.cancel()
        raise
    prep.finish()


class Interrupted(KeyboardInterrupt):
    """Ctrl-C during a scenario run: ``runs`` finished, ``not_run`` names the rest (the
    variant that was running included)."""

    def __init__(self, runs: tuple[VariantRun, ...], not_run: tuple[str, ...]) -> None:
        super().__init__(f"interrupted; not run: {', '.join(not_run)}")
        self.runs = runs
        self.not_run = not_run


def run_scenario(
    scenario: Scenario,
    progress: Callable[[Variant], Callable[[int, int], None] | None] | None = None,
    only: "tuple[str | Variant, ...] | str | Variant" = (),
    sinks: SinkFactory | None = None, checkpointing=None, resume_from=None,
) -> tuple[VariantRun, ...]:
    """Run the comparison set (or the variants in ``only``: names or Variant objects,
    one or several; an unknown name raises ScenarioError) in order.

    ``progress(variant)`` returns the per-step progress callback of that variant;
    ``sinks``: see the module docstring. Ctrl-C raises :class:`Interrupted` with the
    variants that finished. ``checkpointing``/``resume_from`` (:func:`run_variant`) are of
    one run: refused for several variants."""
    if isinstance(only, (str, Variant)):
        only = (only,)  # one name, not its letters
    wanted = {variant_of(scenario, v).name for v in only}
    todo = [v for v in scenario.comparison() if not wanted or v.name in wanted]
    if (checkpointing is not None or resume_from is not None) and len(todo) != 1:
        raise ScenarioError(f"{scenario.path}: checkpoints are of one run; choose one variant "
                            f"(variants: {', '.join(v.name for v in todo)})")
    runs: list[VariantRun] = []
    try:
        compile_fused(scenario, todo)
    except KeyboardInterrupt:
        raise Interrupted((), tuple(x.name for x in todo)) from None
    for i, v in enumerate(todo):
        try:
            runs.append(run_variant(scenario, v, progress(v) if progress else None, sinks,
                                    checkpointing, resume_from))
        except KeyboardInterrupt:
            raise Interrupted(tuple(runs), tuple(x.name for x in todo[i:])) from None
    return tuple(runs)
