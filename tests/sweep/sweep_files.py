"""Small sweep files for the tests: the uncertain scenario cut short, with a sweep section."""

from __future__ import annotations

from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
UNCERTAIN = ROOT / "scenarios" / "uncertain.yaml"

TINY_SWEEP = """
sweep:
  variants: [pd, cmac_smc]
  samples: 3
  seed: 7
  parameters:
    plant.m1: {relative: 0.1}
    disturbance.gain: {uniform: [0.0, 3.0]}
    plant.Lm1: {grid: [0.9, 1.1]}
  bands:
    abs_e_A: abs(reference.q1_ref - plant.q1)
"""


def scenario_with_sweep(folder: Path, sweep: str = TINY_SWEEP, stop_time: float = 0.5,
                        name: str = "tiny.yaml") -> Path:
    """uncertain.yaml with ``stop_time`` and ``sweep`` appended, written into ``folder``."""
    text = UNCERTAIN.read_text().replace("stop_time: 10.0", f"stop_time: {stop_time}")
    text = text.replace("name: uncertain", "name: tiny")
    path = Path(folder) / name
    path.write_text(text + sweep)
    return path
