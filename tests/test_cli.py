"""The command line's help and version, progress reports, and the parallel runner of ``mm-dyn reproduce all``."""

from __future__ import annotations

import io
import re
import subprocess
import sys
from importlib.metadata import version
from pathlib import Path

import pytest

import mm_dyn
from mm_dyn import cli, experiments
from mm_dyn.experiments.runner import Job, run_jobs
from mm_dyn.progress import Progress, step


def test_version_is_the_installed_distributions(capsys):
    with pytest.raises(SystemExit) as stop:
        cli.main(["--version"])
    assert stop.value.code == 0
    printed = capsys.readouterr().out.strip()
    assert printed == f"mm-dyn {version('mm-dyn')}" == f"mm-dyn {mm_dyn.__version__}"


def test_help_lists_every_command_with_a_line(capsys):
    with pytest.raises(SystemExit):
        cli.main(["--help"])
    text = capsys.readouterr().out
    commands = re.findall(r"^    (\w[\w-]*)\s{2,}\S", text, re.M)
    assert {"info", "check", "reproduce", "view"} <= set(commands)
    with pytest.raises(SystemExit):
        cli.main(["reproduce", "--help"])
    text = capsys.readouterr().out
    for name in experiments.EXPERIMENTS:
        assert name in text


def test_unknown_experiment_is_an_argparse_error(capsys):
    with pytest.raises(SystemExit) as stop:
        cli.main(["reproduce", "no-such-experiment"])
    assert stop.value.code == 2
    assert "invalid choice" in capsys.readouterr().err


def test_progress_prints_a_line_per_interval_and_a_last_one():
    out = io.StringIO()
    with Progress("search", total=4, unit="plan", interval=0.0, stream=out, bar=False) as bar:
        for k in range(4):
            bar.update(1, V_o=10.0 - k)
    lines = out.getvalue().splitlines()
    assert len(lines) == 5  # one per update (interval 0) and the closing one
    assert lines[0].startswith("search: 1/4 plans, V_o=10")
    assert lines[-1].startswith("search: 4/4 plans, V_o=7") and lines[-1].endswith("done")


def test_progress_is_silent_when_disabled_and_rate_limited_otherwise():
    out = io.StringIO()
    with Progress("quiet", enabled=False, stream=out) as bar:
        bar.update(5)
    assert out.getvalue() == ""
    out = io.StringIO()
    with Progress("slow", interval=3600.0, stream=out, bar=False) as bar:
        for _ in range(100):
            bar.update(1)
    assert out.getvalue().splitlines() == [out.getvalue().splitlines()[-1]]  # only the closing line
    assert "100 its" in out.getvalue()


def test_progress_bar_on_request_writes_tqdm_output():
    out = io.StringIO()
    with Progress("bar", total=3, stream=out, bar=True) as bar:
        bar.update(3)
    assert "3/3" in out.getvalue() and "bar" in out.getvalue()


def test_step_reports_its_time_also_when_it_raises():
    out = io.StringIO()
    with pytest.raises(ZeroDivisionError), step("divide", stream=out):
        _ = 1 / 0
    first, last = out.getvalue().splitlines()
    assert first == "-- divide ..."
    assert re.fullmatch(r"-- divide: \d+\.\d s", last)


def _job(tmp_path: Path, name: str, code: str) -> Job:
    return Job(name, [sys.executable, "-c", code], tmp_path / f"{name}.log")


def test_run_jobs_runs_in_parallel_prints_status_and_reports_failures(tmp_path, capsys):
    slow = "import time\nfor k in range(6):\n    print('step', k, flush=True)\n    time.sleep(0.25)\n"
    jobs = [_job(tmp_path, "slow", slow), _job(tmp_path, "fails", "import sys; print('boom'); sys.exit(3)")]
    with pytest.raises(mm_dyn.ExperimentError) as err:
        run_jobs(jobs, 2, interval=0.2)
    assert list(err.value.failed) == ["fails"]
    text = capsys.readouterr().out
    assert "== fails: FAILED (exit status 3)" in text and "boom" in text
    assert "== slow: done in" in text and "step 5" in text
    # status lines name the running job with its latest output while it runs
    assert re.search(r"\[\s*\d+ s\] slow \d+ s: step \d", text)
    assert "all done in" in text


def test_run_jobs_respects_the_limit(tmp_path, capsys):
    code = "import time, pathlib; pathlib.Path({p!r}).write_text(str(time.time())); time.sleep(0.5)"
    stamps = [tmp_path / f"t{k}" for k in range(2)]
    jobs = [_job(tmp_path, f"j{k}", code.format(p=str(s))) for k, s in enumerate(stamps)]
    times = run_jobs(jobs, 1, interval=60.0)
    capsys.readouterr()
    assert set(times) == {"j0", "j1"}
    t0, t1 = (float(s.read_text()) for s in stamps)
    assert t1 - t0 >= 0.45  # one at a time: the second started after the first ended


def test_run_jobs_gives_each_job_one_blas_thread_unless_the_user_set_it(tmp_path, capsys, monkeypatch):
    from mm_dyn.experiments.runner import BLAS_THREAD_VARIABLES
    from tests import conftest

    code = f"import os; print(' '.join(os.environ.get(k, '-') for k in {BLAS_THREAD_VARIABLES!r}))"
    for var in BLAS_THREAD_VARIABLES:
        monkeypatch.delenv(var, raising=False)
    monkeypatch.setenv("OMP_NUM_THREADS", "3")  # the user's choice is kept
    run_jobs([_job(tmp_path, "env", code)], 1, interval=60.0)
    capsys.readouterr()
    seen = dict(zip(BLAS_THREAD_VARIABLES, (tmp_path / "env.log").read_text().split(), strict=True))
    assert seen == {"OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "3", "MKL_NUM_THREADS": "1"}
    assert conftest.BLAS_THREAD_VARIABLES == BLAS_THREAD_VARIABLES  # the test workers limit the same ones


def test_cli_module_runs_as_a_program():
    res = subprocess.run([sys.executable, "-m", "mm_dyn.cli", "--version"], capture_output=True, text=True, check=True)
    assert res.stdout.strip() == f"mm-dyn {mm_dyn.__version__}"


def _alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/status").read_text()
    except FileNotFoundError:
        return False
    return "State:\tZ" not in state  # a zombie has ended


@pytest.mark.skipif(not Path("/proc").is_dir(), reason="reads process states from /proc (Linux)")
def test_interrupted_run_stops_the_jobs_and_what_they_started(tmp_path, monkeypatch, capsys):
    import time as real_time

    from mm_dyn.experiments import runner

    pid_file = tmp_path / "grandchild.pid"
    code = (
        "import subprocess, sys, time, pathlib\n"
        "p = subprocess.Popen([sys.executable, '-c', 'import time; time.sleep(60)'])\n"
        f"pathlib.Path({str(pid_file)!r}).write_text(str(p.pid))\n"
        "time.sleep(60)\n"
    )

    class Clock:
        perf_counter = staticmethod(real_time.perf_counter)

        @staticmethod
        def sleep(seconds):
            real_time.sleep(seconds)
            if pid_file.exists() and pid_file.read_text():
                raise KeyboardInterrupt

    monkeypatch.setattr(runner, "time", Clock)
    with pytest.raises(KeyboardInterrupt):
        run_jobs([_job(tmp_path, "sleeper", code)], 1, interval=60.0)
    grandchild = int(pid_file.read_text())
    deadline = real_time.perf_counter() + 5.0
    while _alive(grandchild) and real_time.perf_counter() < deadline:
        real_time.sleep(0.05)
    assert not _alive(grandchild), "a process started by an interrupted experiment outlived the command"


def test_jobs_run_at_their_niceness(tmp_path, capsys):
    import os

    base = os.nice(0)
    code = "import os; print('niceness', os.nice(0))"
    jobs = [_job(tmp_path, "normal", code), _job(tmp_path, "lower", code)]
    jobs[1].nice = 7
    run_jobs(jobs, 2, interval=60.0)
    capsys.readouterr()
    assert f"niceness {base}" in jobs[0].log.read_text()
    assert f"niceness {min(base + 7, 19)}" in jobs[1].log.read_text()


def test_run_all_lowers_all_but_the_longest(tmp_path, monkeypatch):
    from mm_dyn.experiments import runner

    seen = {}

    def fake_run_jobs(pending, jobs, interval=None):
        seen.update({j.name: j.nice for j in pending})
        return {}

    monkeypatch.setattr(runner, "run_jobs", fake_run_jobs)
    runner.run_all(["sliding-mode", "check", "planning"], tmp_path, jobs=2)
    assert seen == {"planning": 0, "sliding-mode": runner.LOWER_PRIORITY, "check": runner.LOWER_PRIORITY}
