"""Figure files: every format written and readable by its magic bytes, the same bytes
twice, the dpi and format options of ``cosim run``."""

import numpy as np
import pytest

from cosim.master import Recording
from cosim.report.figure_render import FigureFormatError, parse_formats
from cosim.report.figures import write_figures
from cosim.scenario import FigureSpec, PanelSpec, Variant, VariantRun, XYSpec
from cosim.signals import parse_expression as px

T = np.arange(3001) * 1e-3
FIGURES = (FigureSpec("e", "errors", (PanelSpec((px("p.q"),), (px("r.q"),)),), zoom=((0.5, 1.0),), events=(1.5,)),
           FigureSpec("path", "", (), XYSpec(px("p.q"), px("r.q"), px("r.q"), px("p.q"))))
MAGIC = {"png": b"\x89PNG\r\n\x1a\n", "svg": b"<?xml", "pdf": b"%PDF-"}


def _runs():
    return [VariantRun(Variant(n, n.upper()),
                       Recording(("p.q", "r.q"), T, np.column_stack([np.sin(k * T), np.cos(T)])),
                       signal_units={"p.q": "rad", "r.q": "rad"}) for k, n in ((1.0, "a"), (1.1, "b"))]


def test_every_format_is_written_and_starts_with_its_magic_bytes(tmp_path):
    paths = write_figures(_runs(), FIGURES, tmp_path, "demo", ("png", "svg", "pdf"))
    assert sorted(p.name for p in paths) == sorted(f"{f}.{x}" for f in ("e", "path") for x in MAGIC)
    for p in paths:
        assert p.read_bytes().startswith(MAGIC[p.suffix[1:]]), p
    svg = (tmp_path / "e.svg").read_text()
    assert "<dc:date>" not in svg and "</svg>" in svg


def test_png_and_svg_bytes_are_the_same_run_to_run(tmp_path, monkeypatch):
    one, two = tmp_path / "1", tmp_path / "2"
    for out in (one, two):  # each drawn anew: a cache of its own
        monkeypatch.setenv("XDG_CACHE_HOME", str(out) + "-cache")
        write_figures(_runs(), FIGURES, out, "demo", ("png", "svg"))
    for name in ("e.png", "e.svg", "path.png", "path.svg"):
        assert (one / name).read_bytes() == (two / name).read_bytes(), name


def test_dpi_sets_the_pixel_size(tmp_path):
    import struct

    sizes = []
    for dpi in (50, 100):
        write_figures(_runs(), FIGURES[:1], tmp_path / str(dpi), "", ("png",), dpi)
        head = (tmp_path / str(dpi) / "e.png").read_bytes()[16:24]
        sizes.append(struct.unpack(">II", head))
    assert sizes[1][0] == pytest.approx(2 * sizes[0][0], abs=2)


def test_formats_parsed_and_unknown_names_refused():
    assert parse_formats("png, SVG,png,pdf") == ("png", "svg", "pdf")
    with pytest.raises(FigureFormatError, match="--figure-format: 'jpg' is not one of png, svg, pdf"):
        parse_formats("png,jpg")


@pytest.mark.parametrize("argv, message", [
    (["--figure-format", "gif"], "'gif' is not one of png, svg, pdf"),
    (["--dpi", "0"], "expected a positive number of dots per inch"),
    (["--dpi", "many"], "expected a positive number of dots per inch"),
])
def test_cli_refuses_bad_figure_options(argv, message, capsys):
    from cosim.cli import main

    with pytest.raises(SystemExit) as exc:
        main(["run", "scenarios/uncertain.yaml", *argv])
    assert exc.value.code == 2
    assert message in capsys.readouterr().err



def _split(monkeypatch, jobs, cost):
    """(the child's jobs, this process's jobs) of draw_in_two, the child run in place."""
    import cosim.report.figures as figures

    drawn: list = []
    child: list = []

    class Done:
        exitcode = 0

        def join(self):
            pass

    def fork(work):
        before = len(drawn)
        work()
        child.extend(drawn[before:])
        return Done()

    monkeypatch.setattr(figures, "_fork", fork)
    figures.draw_in_two(jobs, drawn.append, cost=cost)
    return child, drawn[len(child):]


def test_draw_in_two_balances_the_halves_by_cost_and_draws_each_job_once(monkeypatch):
    costs = [2, 8, 8, 4, 2, 8, 4, 2, 2, 8, 1]  # the uncertain scenario's panels per figure
    theirs, mine = _split(monkeypatch, list(range(len(costs))), lambda j: costs[j])
    assert sorted(theirs + mine) == list(range(len(costs)))
    total = sum(costs)
    best = min(abs(2 * sum(c for j, c in enumerate(costs) if mask >> j & 1) - total)
               for mask in range(1 << len(costs)))
    assert abs(2 * sum(costs[j] for j in theirs) - total) <= best + 1
    # without costs: every other job, as before
    theirs, mine = _split(monkeypatch, list(range(len(costs))), None)
    assert theirs == list(range(1, len(costs), 2)) and mine == list(range(0, len(costs), 2))
