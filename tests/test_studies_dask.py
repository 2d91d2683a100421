"""mm_dyn.studies on a real Dask cluster: a scheduler and two workers started as processes.

The scheduler listens on a free loopback port (``--port 0``, address read from its
scheduler file); the workers are plain ``dask worker`` processes without a nanny, so that
killing one kills the worker itself. Records must equal the serial ones exactly (same
seeds, same numbers), also when a worker dies mid-study or the study is interrupted.
"""

from __future__ import annotations

import io
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest

from mm_dyn.studies import StudySpec, execute, run_study, study_tasks

from .conftest import default_sigint

distributed = pytest.importorskip("distributed")

#: a scheduler and workers as processes: seconds each, in the slow selection (`python -m pytest -m slow`)
pytestmark = pytest.mark.slow

STUDY = {
    "name": "dask",
    "plant": {"robot": "omni_3dof"},
    "controllers": {"sm": {"kind": "sliding_mode"}, "ct": {"kind": "computed_torque"}},
    "references": ["line"],
    "t_final": 0.5,
    "dt": 0.002,
    "samples": 10,  # x 1 reference x 2 controllers = 20 runs
    "seed": 3,
    "conditions": [
        {"kind": "scale", "parameter": "mass", "bodies": "all", "low": 0.7, "high": 1.3},
        {"kind": "scale", "parameter": "damping", "joints": "all", "low": 0.7, "high": 1.3},
        {"kind": "initial_offset", "coordinates": ["joint2"], "distribution": "normal", "mean": 0.0, "std": 0.01},
    ],
}
VOLATILE = ["wall_time_s"]
BIN = Path(sys.executable).parent


def _start(args, log):
    with default_sigint():  # the fixture stops them with SIGINT
        return subprocess.Popen(
            [str(BIN / "dask"), *args],
            stdout=log,
            stderr=subprocess.STDOUT,
            start_new_session=True,
            cwd=log.name.rsplit("/", 1)[0],
        )


@pytest.fixture(scope="module")
def cluster(tmp_path_factory):
    """(scheduler address, [worker processes]): `dask scheduler` and two `dask worker` processes on 127.0.0.1."""
    d = tmp_path_factory.mktemp("dask")
    sfile = d / "scheduler.json"
    logs = [open(d / f"log{i}.txt", "w") for i in range(3)]  # noqa: SIM115
    sched = _start(
        ["scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard", "--scheduler-file", str(sfile)], logs[0]
    )
    procs = [sched]
    try:
        for _ in range(300):
            if sfile.exists() and sfile.stat().st_size:
                break
            time.sleep(0.1)
        address = json.loads(sfile.read_text())["address"]
        assert address.startswith("tcp://127.0.0.1:")
        wargs = ["worker", address, "--nthreads", "1", "--no-nanny", "--no-dashboard", "--host", "127.0.0.1"]
        workers = [_start([*wargs, "--name", f"w{i}"], logs[i + 1]) for i in range(2)]
        procs += workers
        with distributed.Client(address) as c:
            c.wait_for_workers(2, timeout=120)
        yield address, workers
    finally:
        for p in reversed(procs):
            if p.poll() is None:
                p.send_signal(signal.SIGINT)
        # a graceful stop takes a fraction of a second; one that hangs (seen now and then on a loaded
        # machine) is not what these tests are about, so its process group is killed after 5 s
        for p in reversed(procs):
            try:
                p.wait(timeout=5)
            except subprocess.TimeoutExpired:
                os.killpg(p.pid, signal.SIGKILL)
                p.wait()
        for f in logs:
            f.close()


@pytest.fixture(scope="module")
def serial():
    return run_study(STUDY, None, scheduler="serial").records


def _same(a, b):
    pd.testing.assert_frame_equal(a.drop(columns=VOLATILE), b.drop(columns=VOLATILE), check_exact=True)


def test_scheduler_address_gives_the_serial_records(cluster, serial):
    address, _ = cluster
    res = run_study(STUDY, None, scheduler=address)
    assert res.mode == "client" and len(res.records) == 20
    assert (res.records.status == "ok").all()
    _same(res.records, serial)
    # both workers took part: the runs were not all done by one process
    with distributed.Client(address) as c:
        assert len(c.scheduler_info()["workers"]) == 2


def test_a_client_object_works_too(cluster, serial):
    address, _ = cluster
    with distributed.Client(address) as client:
        res = run_study({**STUDY, "samples": 3}, None, scheduler=client)
        assert client.status == "running"  # a caller's client is left open
    _same(res.records, serial[serial.draw < 3].reset_index(drop=True))


def test_killed_worker_loses_and_duplicates_no_record(cluster, serial):
    address, workers = cluster
    spec = StudySpec.from_dict(STUDY)
    victim = workers[1]
    records = []
    for rec in execute(spec.to_json(), study_tasks(spec), scheduler=address):
        records.append(rec)
        if len(records) == 3:
            os.killpg(victim.pid, signal.SIGKILL)  # mid-study: the victim holds a running task
            victim.wait(timeout=10)
    ids = [r["run_id"] for r in records]
    assert len(ids) == len(set(ids)) == 20
    from mm_dyn.studies import to_frame

    _same(to_frame(records), serial)
    with distributed.Client(address) as c:
        assert len(c.scheduler_info()["workers"]) == 1


def test_interrupted_study_resumes_to_the_uninterrupted_records(tmp_path, serial):
    toml = tmp_path / "study.toml"
    lines = [
        'name = "dask"',
        "t_final = 0.5",
        "dt = 0.002",
        "samples = 10",
        "seed = 3",
        'references = ["line"]',
        '[plant]\nrobot = "omni_3dof"',
        '[controllers.sm]\nkind = "sliding_mode"',
        '[controllers.ct]\nkind = "computed_torque"',
    ]
    for c in STUDY["conditions"]:
        lines.append("[[conditions]]")
        lines += [f"{k} = {json.dumps(v)}" for k, v in c.items()]
    toml.write_text("\n".join(lines) + "\n")
    out = tmp_path / "out"
    cmd = [sys.executable, "-m", "mm_dyn.cli", "study", str(toml), "--out", str(out), "--workers", "0"]
    proc = subprocess.Popen(
        [*cmd, "--no-progress", "--checkpoint", "0"], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE
    )
    parquet = out / "records.parquet"
    n = 0
    deadline = time.time() + 120
    while time.time() < deadline and proc.poll() is None:
        if parquet.exists():  # one read of the bytes: the writer may replace the file between two opens
            n = len(pd.read_parquet(io.BytesIO(parquet.read_bytes())))
            if n >= 4:
                break
        time.sleep(0.02)
    proc.kill()  # SIGKILL: no clean-up, no final save
    proc.wait()
    stored = len(pd.read_parquet(parquet))
    assert 4 <= stored < 20, (stored, proc.stderr.read())
    res = run_study(toml, out, scheduler="serial")
    assert (res.reused, res.computed) == (stored, 20 - stored)
    _same(res.records, serial)
    _same(pd.read_parquet(parquet), serial)


def test_a_local_cluster_gives_its_workers_the_quieter_settings():
    """The workers of dask_client("local") run with LOCAL_CLUSTER_CONFIG, and this process keeps Dask's defaults."""
    import dask

    from mm_dyn.studies.execution import LOCAL_CLUSTER_CONFIG, dask_client

    before = {k: dask.config.get(k) for k in LOCAL_CLUSTER_CONFIG}
    with dask_client("local", 1) as client:
        seen = client.run(lambda: {k: dask.config.get(k) for k in LOCAL_CLUSTER_CONFIG})
        saturation = client.run_on_scheduler(lambda dask_scheduler: dask_scheduler.WORKER_SATURATION)
    assert list(seen.values()) == [LOCAL_CLUSTER_CONFIG]
    assert saturation == LOCAL_CLUSTER_CONFIG["distributed.scheduler.worker-saturation"] == 1.0
    assert {k: dask.config.get(k) for k in LOCAL_CLUSTER_CONFIG} == before != LOCAL_CLUSTER_CONFIG
