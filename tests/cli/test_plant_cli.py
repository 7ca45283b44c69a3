"""`cosim plant simulate`, in process: final state printed, PNG written, one-line errors."""

import re

import numpy as np
import pytest

from cosim.cli import main
from cosim.components.fivebar import FiveBarParameters
from cosim.components.fivebar.demo import simulate_open_loop


def test_simulate_prints_final_state_and_writes_png(tmp_path, capsys):
    rc = main(["plant", "simulate", "--tau", "0.05", "0.1", "--time", "0.5",
               "--param", "delta1=0.2", "--out", str(tmp_path)])
    out = capsys.readouterr().out
    assert rc == 0
    png = tmp_path / "fivebar.png"
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 10_000
    q1 = float(re.search(r"q1 = (-?[0-9.]+) rad", out).group(1))
    run = simulate_open_loop(FiveBarParameters(delta1=0.2), (0.05, 0.1, 0.0, 0.0), 0.5)
    assert q1 == pytest.approx(run.states[-1, 0], abs=1e-6)
    assert abs(run.states[-1, 0] - 1.8) > 0.01  # the torque moved the arm


@pytest.mark.parametrize("argv, words", [
    (["--param", "foo=1"], ["unknown five-bar parameter", "'foo'"]),
    (["--param", "L1=abc"], ["--param L1 must be a number", "abc"]),
    (["--param", "L1=nan"], ["--param L1 must be finite"]),
    (["--param", "L1"], ["NAME=VALUE"]),
    (["--param", "mode=3"], ["'mode'", "+1 or -1"]),
    (["--time", "-1"], ["simulation time"]),
    (["--param", "q1_0=2.6", "--param", "q2_0=0.4"], ["initial pose refused", "cannot close"]),
    (["--tau", "0.3", "-0.3", "--param", "Lm1=0.01", "--param", "Lm2=0.01"],
     ["refused at t =", "closure"]),
])
def test_bad_input_is_one_line_error(tmp_path, capsys, argv, words):
    rc = main(["plant", "simulate", "--time", "0.5", "--out", str(tmp_path), *argv])
    err = capsys.readouterr().err.strip()
    assert rc == 1
    assert err.startswith("cosim: error:") and "\n" not in err
    for w in words:
        assert w in err
    assert not (tmp_path / "fivebar.png").exists()


def test_simulation_is_deterministic_across_processes(tmp_path):
    """The same open-loop run in this process and in a fresh interpreter: the same bits."""
    import subprocess
    import sys

    a = simulate_open_loop(FiveBarParameters(), (0.05, 0.1, 0.0, 0.0), 0.2)
    code = ("import numpy as np, sys; from cosim.components.fivebar.demo import simulate_open_loop; "
            "from cosim.components.fivebar import FiveBarParameters; "
            "np.save(sys.argv[1], simulate_open_loop(FiveBarParameters(), (0.05, 0.1, 0.0, 0.0), 0.2).states)")
    subprocess.run([sys.executable, "-c", code, str(tmp_path / "b.npy")], check=True)
    assert np.array_equal(a.states, np.load(tmp_path / "b.npy"))


def test_default_torques_hold_the_initial_pose_against_gravity(tmp_path, capsys):
    from cosim.components.fivebar import model

    rc = main(["plant", "simulate", "--time", "1", "--out", str(tmp_path)])
    out = capsys.readouterr().out
    assert rc == 0 and "(holding q0)" in out
    p = FiveBarParameters()
    g0 = np.array(model().gravity([p.q1_0, p.q2_0], p.vector())).ravel()
    tau = [float(v) for v in re.search(r"tau = \((\S+), (\S+)\) N.m", out).groups()]
    assert tau == pytest.approx(g0, rel=1e-5)
    # an equilibrium: the pose stays put (it drifts away only from rounding, at +0.2 1/s)
    q1 = float(re.search(r"q1 = (-?[0-9.]+) rad", out).group(1))
    assert abs(q1 - p.q1_0) < 1e-6
    # and without the holding torques gravity moves it
    run = simulate_open_loop(p, (0.0, 0.0, 0.0, 0.0), 1.0)
    assert abs(run.states[-1, 0] - p.q1_0) > 1e-2


def test_unwritable_output_folder_is_one_line_error(tmp_path, capsys):
    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    rc = main(["plant", "simulate", "--time", "0.1", "--out", str(blocker / "sub")])
    err = capsys.readouterr().err.strip()
    assert rc == 1 and err.startswith("cosim: error:") and "\n" not in err
    assert str(blocker) in err
