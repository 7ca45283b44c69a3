"""What ran: a file's hash, the git commit of its repository and the dirty flag, versions;
no failure where git or the repository is absent."""

import hashlib
import subprocess

import pytest

from cosim.report.html.provenance import file_facts, git_state, versions


def test_hash_of_the_bytes(tmp_path):
    f = tmp_path / "s.yaml"
    f.write_bytes(b"name: x\n")
    facts = file_facts(f)
    assert facts["sha256"] == hashlib.sha256(b"name: x\n").hexdigest()
    assert file_facts(tmp_path / "missing.yaml")["sha256"] is None


def test_git_commit_and_dirty(tmp_path):
    if subprocess.run(["git", "--version"], capture_output=True).returncode != 0:
        pytest.skip("no git")
    repo = tmp_path / "repo"
    repo.mkdir()
    f = repo / "s.yaml"
    f.write_text("a: 1\n")
    git = ["git", "-C", str(repo), "-c", "user.name=t", "-c", "user.email=t@t"]
    subprocess.run(git + ["init", "-q"], check=True)
    assert git_state(f) is None  # a repository without a commit: nothing to name
    subprocess.run(git + ["add", "s.yaml"], check=True)
    subprocess.run(git + ["commit", "-qm", "x"], check=True)
    head = subprocess.run(git + ["rev-parse", "HEAD"], capture_output=True, text=True).stdout.strip()
    assert git_state(f) == {"commit": head, "dirty": False}
    f.write_text("a: 2\n")
    assert git_state(f) == {"commit": head, "dirty": True}


def test_outside_a_repository(tmp_path, monkeypatch):
    monkeypatch.setenv("GIT_CEILING_DIRECTORIES", str(tmp_path))
    (tmp_path / "s.yaml").write_text("a: 1\n")
    assert git_state(tmp_path / "s.yaml") is None


def test_no_git_at_all(tmp_path, monkeypatch):
    monkeypatch.setenv("PATH", str(tmp_path))  # no git executable to be found
    assert git_state(tmp_path) is None


def test_versions():
    import casadi
    import numpy

    v = versions()
    assert v["casadi"] == casadi.__version__ and v["numpy"] == numpy.__version__
    assert set(v) == {"cosim", "casadi", "fmpy", "numpy", "python"}
