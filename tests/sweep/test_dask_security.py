"""The local Dask cluster: TLS with this run's own certificates, no HTTP routes, ephemeral ports;
scheduler addresses checked before connecting, an unreachable one a one-line error."""

from __future__ import annotations

import subprocess
import sys
import time
import urllib.error
import urllib.request
from pathlib import Path

import pytest

from bipedlab import ParameterError
from bipedlab.parallel import DaskBackend, validate_scheduler_address

SRC = Path(__file__).resolve().parents[2] / "src"
ROOT = SRC.parent


def _ok_task(params: dict, seed: int) -> dict:
    return {"status": "ok", "metrics": {"seed": seed}}


def test_local_cluster_refuses_clients_without_its_certificate():
    import distributed

    backend = DaskBackend(1)
    try:
        address = backend.cluster.scheduler_address
        assert address.startswith("tls://127.0.0.1:")
        assert not address.endswith(":8786")  # an ephemeral port
        # our own client works
        (row,) = backend.result(backend.submit(_ok_task, [("a", {}, 7, 0)]))
        assert row["status"] == "ok" and row["metrics"]["seed"] == 7
        # a plain TCP client (no TLS at all) is cut off
        with pytest.raises((OSError, TimeoutError)):
            distributed.Client(address.replace("tls://", "tcp://"), timeout="3s")
        # a TLS client with a certificate of another CA (another user's) is refused
        with pytest.raises((OSError, TimeoutError)):
            distributed.Client(address, timeout="3s", security=distributed.Security.temporary())
        # no HTTP routes: the scheduler's HTTP server (ephemeral, loopback) answers 404 to all
        port = backend.cluster.scheduler.http_server.port
        assert port != 8787
        for path in ("/health", "/metrics", "/info/main/workers.html", "/status"):
            with pytest.raises(urllib.error.HTTPError) as info:
                urllib.request.urlopen(f"http://127.0.0.1:{port}{path}", timeout=5)
            assert info.value.code == 404, path
    finally:
        backend.close()


@pytest.mark.parametrize(
    "bad",
    ["not a url", "tcp://", "tcp://host", "http://host:8786", "tcp://h:0", "tcp://h:99999", 5],
)
def test_malformed_scheduler_address_is_a_parameter_error(bad):
    with pytest.raises(ParameterError) as info:
        validate_scheduler_address(bad)
    assert info.value.name == "scheduler"


def test_scheduler_address_forms_accepted():
    for good in (
        "tcp://127.0.0.1:8786",
        "tls://node-3.lab.example:9000",
        "10.0.0.2:8786",
        "tcp://[::1]:8786",
    ):
        assert validate_scheduler_address(good) == good


def _cli(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "bipedlab.cli", *args],
        capture_output=True,
        text=True,
        timeout=120,
        env={"PYTHONPATH": str(SRC), "PATH": "/usr/bin:/bin"},
    )


@pytest.mark.parametrize("address", ["not a url", "tcp://127.0.0.1:1"])
def test_sweep_cli_bad_scheduler_is_one_line_exit_2(address, tmp_path):
    t0 = time.perf_counter()
    r = _cli(
        "sweep",
        str(ROOT / "examples" / "toy_grid.toml"),
        "--scheduler",
        address,
        "--out",
        str(tmp_path / "out"),
        "--no-progress",
    )
    assert r.returncode == 2, r.stderr
    assert r.stderr.count("\n") == 1 and address in r.stderr, r.stderr
    assert "Traceback" not in r.stderr
    assert time.perf_counter() - t0 < 60.0  # nothing listening: the 5 s connect timeout


@pytest.mark.parametrize(
    "address",
    ["not a url", pytest.param("tcp://127.0.0.1:1", marks=pytest.mark.slow)],  # 5 s timeout
)
def test_basin_cli_bad_scheduler_is_one_line_exit_2(address, tmp_path):
    r = _cli(
        "passive",
        "basin",
        "compass",
        "--n",
        "4",
        "--executor",
        "dask",
        "--scheduler",
        address,
        "--out",
        str(tmp_path / "b.png"),
    )
    assert r.returncode == 2 and r.stderr.count("\n") == 1 and address in r.stderr, r.stderr
