"""Study machinery: validation before running, isolation of failures and dead workers,
resume after kill -9, determinism, Dask LocalCluster = local processes.

The case functions (tests/integration/study_cases.py) stand in for the coupled
simulation; they build real result files quickly."""

from __future__ import annotations

import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest

from railbridge.config import ConfigError
from railbridge.results import SimulationResult
from railbridge.studies import load_study, run_cases, write_summary
from railbridge.studies.executor import connect_dask, result_path

HERE = Path(__file__).parent
SPEEDS = [40, 50, 60, 70]


def _study(tmp_path, axes='speed_kmh = [40, 50, 60, 70]\n"irregularity.class" = [3, 4]\n', extra=""):
    path = tmp_path / "study.toml"
    path.write_text(f'kind = "study"\nname = "t"\nbase = "default"\n{extra}[axes]\n{axes}')
    return path


def test_cases_expand_the_axes_and_ids_are_stable(tmp_path):
    study = load_study(_study(tmp_path))
    assert len(study.cases) == 8
    again = load_study(_study(tmp_path))
    assert [c.id for c in study.cases] == [c.id for c in again.cases]
    assert len({c.id for c in study.cases}) == 8


def test_the_120_kmh_slice_shares_its_run_files_with_the_paper_study():
    # scenarios/paper_study_120.toml is run as a slice into the paper study's folder: its
    # cases must be the paper study's 120 km/h cases, with the same ids (run file names)
    from railbridge.paths import scenarios_dir

    paper = load_study(scenarios_dir() / "paper_study.toml")
    part = load_study(scenarios_dir() / "paper_study_120.toml")
    assert len(paper.cases) == 72 and len(part.cases) == 8
    at_120 = {c.id: c.scenario for c in paper.cases if c.scenario["speed_kmh"] == 120}
    assert {c.id: c.scenario for c in part.cases} == at_120


@pytest.mark.parametrize(
    "axes,message",
    [
        ("speed_kmh = []\n", "axes.speed_kmh must be a non-empty list"),
        ("sped_kmh = [40]\n", "axes.sped_kmh: not a scenario field; did you mean 'speed_kmh'?"),
        ("speed_kmh = [40, 250]\n", "speed_kmh must be ≤ 200 [km/h], got 250"),
        ("speed_kmh = [0]\n", "speed_kmh must be > 0 [km/h], got 0"),
        ('load_case = ["full"]\n', "axes.load_case: 'full' is not defined in [load_cases]"),
    ],
)
def test_bad_study_is_rejected_before_anything_runs(tmp_path, axes, message):
    with pytest.raises(ConfigError) as info:
        load_study(_study(tmp_path, axes))
    assert any(message in e for e in info.value.errors), info.value.errors
    assert not (tmp_path / "out").exists()


def test_scheduler_that_does_not_answer_is_a_clear_error():
    pytest.importorskip("dask.distributed")
    with socket.socket() as s:  # a free local port with nobody listening
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    start = time.monotonic()
    with pytest.raises(ValueError, match=f"Dask scheduler tcp://127.0.0.1:{port} did not answer within 2 s"):
        connect_dask(f"tcp://127.0.0.1:{port}", connect_timeout=2.0)
    assert time.monotonic() - start < 30  # a clear message, not a hang


def test_failing_case_and_dead_worker_leave_other_results_intact(tmp_path):
    study = load_study(_study(tmp_path, "speed_kmh = [40, 50, 60, 70]\n"))
    out = tmp_path / "out"
    failing = run_cases(study.cases, out, workers=2, case_function="study_cases:failing_case")
    assert len(failing.computed) == 3 and len(failing.failed) == 1
    out2 = tmp_path / "out2"
    dying = run_cases(study.cases, out2, workers=2, case_function="study_cases:dying_case")
    assert len(dying.computed) == 3
    assert list(dying.failed.values()) == ["worker process died (crash or kill) while running this case"]
    for case in study.cases:
        if round(case.scenario["speed_kmh"]) != 60:
            assert SimulationResult.load(result_path(out2, case.id)).channels["Q"].shape[1] == 2


def test_same_study_twice_gives_identical_summary(tmp_path):
    study = load_study(_study(tmp_path))
    texts = []
    for name in ("a", "b"):
        run_cases(study.cases, tmp_path / name, workers=2, case_function="study_cases:profile_case")
        texts.append(write_summary(study.cases, tmp_path / name).read_text())
    assert texts[0] == texts[1]
    assert texts[0].count("\n") == 9  # header + 8 cases


def test_rerun_skips_finished_cases(tmp_path):
    study = load_study(_study(tmp_path))
    out = tmp_path / "out"
    first = run_cases(study.cases[:3], out, workers=1, case_function="study_cases:profile_case")
    second = run_cases(study.cases, out, workers=2, case_function="study_cases:profile_case")
    assert (len(first.computed), len(second.skipped), len(second.computed)) == (3, 3, 5)


def test_kill_minus_9_of_the_parent_then_resume(tmp_path):
    study_path = _study(tmp_path, 'speed_kmh = [40, 50, 60, 70, 80, 90]\n"irregularity.class" = [3, 4]\n')
    out = tmp_path / "out"
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(HERE), os.environ.get("PYTHONPATH", "")]),
           "RAILBRIDGE_TEST_CASE_SLEEP": "1.0"}
    cmd = [sys.executable, "-m", "railbridge.cli", "study", str(study_path), "--workers", "2",
           "--out", str(out), "--case-function", "study_cases:slow_case"]
    proc = subprocess.Popen(cmd, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            start_new_session=True)
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and len(list((out / "runs").glob("*.nc"))) < 3:
        time.sleep(0.1)
    os.kill(proc.pid, signal.SIGKILL)  # the parent only, as a crash would
    proc.wait()
    time.sleep(2.5)  # the workers notice their parent is gone and end themselves
    assert _session_members(proc.pid) == []  # no orphaned worker left running
    finished_before = {p.stem for p in (out / "runs").glob("*.nc")}
    assert 3 <= len(finished_before) < 12
    for p in (out / "runs").glob("*.nc"):
        SimulationResult.load(p)  # no corrupt result file under a final name
    study = load_study(study_path)
    resumed = run_cases(study.cases, out, workers=2, case_function="study_cases:profile_case")
    assert set(resumed.skipped) == finished_before
    assert len(resumed.computed) == 12 - len(finished_before)
    assert not list((out / "runs").glob("*.part"))
    assert len(list((out / "runs").glob("*.nc"))) == 12


def _session_members(sid: int) -> list[int]:
    """Live processes of session ``sid`` (the study command was started as its leader)."""
    out = subprocess.run(["ps", "-eo", "pid,sess,stat"], capture_output=True, text=True).stdout
    return [int(p) for p, sess, stat in (line.split()[:3] for line in out.splitlines()[1:])
            if int(sess) == sid and not stat.startswith("Z")]


def test_dask_local_cluster_gives_the_same_results_as_local_processes(tmp_path):
    distributed = pytest.importorskip("dask.distributed")
    study = load_study(_study(tmp_path))
    run_cases(study.cases, tmp_path / "local", workers=2, case_function="study_cases:profile_case")
    local = write_summary(study.cases, tmp_path / "local").read_text()
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster, distributed.Client(cluster) as client:
        client.run(lambda: sys.path.insert(0, str(HERE)))
        progress = run_cases(study.cases, tmp_path / "dask", client=client, case_function="study_cases:profile_case")
    assert len(progress.computed) == 8
    assert write_summary(study.cases, tmp_path / "dask").read_text() == local
