"""``vp4d.sweep`` on Ray: a local Ray cluster on loopback with 2 CPUs runs a
20-task sweep while one of its worker processes is killed, and the sweep
still completes with every row the local engine's, bit for bit."""

import os
import pathlib
import signal
import socket
import subprocess
import sys
import threading
import time

import pytest
from vp4d import sweep

# Ray binds 127.0.0.1 only with these (otherwise it picks the machine's other address).
RAY_ENV = {"RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER": "0", "RAY_USAGE_STATS_ENABLED": "0"}
VARYING = sweep.VARYING_COLUMNS


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture(scope="module")
def cluster():
    ray = pathlib.Path(sys.executable).with_name("ray")
    saved = {k: os.environ.get(k) for k in RAY_ENV}
    os.environ.update(RAY_ENV)
    env = dict(os.environ)
    port = _free_port()
    subprocess.run([str(ray), "get-auth-token", "--generate"], env=env, capture_output=True)
    start = [str(ray), "start", "--head", f"--port={port}", "--node-ip-address=127.0.0.1", "--num-cpus=2"]
    started = subprocess.run(start + ["--include-dashboard=false", "--disable-usage-stats"], env=env, capture_output=True, text=True)
    assert started.returncode == 0, started.stdout + started.stderr
    try:
        yield f"127.0.0.1:{port}"
    finally:
        import ray as ray_module

        if ray_module.is_initialized():
            ray_module.shutdown()
        subprocess.run([str(ray), "stop", "--force"], env=env, capture_output=True)
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v


@pytest.fixture(scope="module")
def spec(corpus):
    # 10 start configurations x 2 planners.
    return {
        "scenarios": [{"path": str(corpus / "split/seq.yaml"), "starts": "all"}],
        "planners": ["sequential", "sequential_unconstrained"],
        "settings": {"render_scale": [0.1]},
    }


def same(rows):
    return sorted(({k: v for k, v in r.items() if k not in VARYING} for r in rows), key=lambda r: r["key"])


def test_a_killed_worker_does_not_stop_the_sweep_and_rows_equal_the_local_engines(tmp_path, cluster, spec):
    out = tmp_path / "ray.parquet"
    killed = []

    def kill_one_worker():
        # Once three rows are in, the worker that planned one of them is at
        # its next task (Ray reuses its workers): kill it there.
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline and not killed:
            rows = sweep.read_rows(out) if out.with_suffix(".csv").is_file() else []
            if len(rows) >= 3:
                pid = int(str(rows[-1]["worker"]).rsplit(":", 1)[1])
                os.kill(pid, signal.SIGKILL)
                killed.append((pid, len(rows)))
            time.sleep(0.02)

    killer = threading.Thread(target=kill_one_worker)
    killer.start()
    rows = sweep.run(spec, out=out, engine="ray", address=cluster)
    killer.join()
    assert killed and killed[0][1] < 20, f"a worker was killed mid-sweep: {killed}"
    assert len(rows) == 20 and all(r["ok"] for r in rows), [r["error"] for r in rows if not r["ok"]]
    pids = {int(str(r["worker"]).rsplit(":", 1)[1]) for r in rows}
    assert len(pids) >= 2, "Ray ran the tasks on several worker processes"
    local = sweep.run(spec, out=tmp_path / "local.csv", engine="local", workers=2)
    assert same(rows) == same(local)


def test_the_command_line_finds_the_cluster_through_ray_address(tmp_path, cluster, spec):
    import json

    path = tmp_path / "spec.json"
    path.write_text(json.dumps({**spec, "scenarios": [{**spec["scenarios"][0], "starts": [0, 1]}]}))
    env = {**os.environ, "RAY_ADDRESS": cluster}
    run = subprocess.run(
        [sys.executable, "-m", "vp4d.sweep", str(path), "--engine", "ray", "--out", str(tmp_path / "r.csv")],
        capture_output=True,
        text=True,
        env=env,
    )
    assert run.returncode == 0, run.stdout + run.stderr
    rows = sweep.read_rows(tmp_path / "r.csv")
    assert len(rows) == 4 and all(r["ok"] for r in rows)
    assert "| sequential | 2 | 0 |" in run.stdout


def test_simulations_run_on_the_cluster_as_on_local_workers(tmp_path, cluster, examples):
    spec = {
        "scenarios": [str(examples / "split.yaml")],
        "planners": ["view_search"],
        "simulate": {"mode": ["offline", "receding"], "deviation": [1], "seeds": [0, 1], "budget_ms": ["inf"]},
    }
    rows = sweep.run(spec, out=tmp_path / "s.csv", engine="ray", address=cluster)
    assert len(rows) == 4 and all(r["ok"] for r in rows), [r["error"] for r in rows]
    assert {r["mode"] for r in rows} == {"offline", "receding"}
    assert same(rows) == same(sweep.run(spec, out=tmp_path / "l.csv", engine="local", workers=2))
