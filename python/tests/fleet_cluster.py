"""A Ray cluster for the fleet tests: a head and two workers, on loopback only.

Ray 2.60 turns ``--node-ip-address 127.0.0.1`` into the machine's own interface address
(``ray._private.services.resolve_ip_for_localhost``: "make sure localhost isn't resolved to
the loopback ip"), so the flag alone does not keep a cluster on loopback. Every process of
the cluster therefore runs inside a network namespace that has only ``lo``: one holder
process is started with ``unshare --net``, and every node and every driver joins its
namespace with ``nsenter``. Inside it, Ray finds no route out and falls back to 127.0.0.1,
which is also what each node is told with ``--node-ip-address``. Only the network is
separate, so process ids are the same inside and out, and a test can find and kill a worker
by its pid.

The cluster stops exactly the processes it started: the holder, each ``ray start --block``
and their descendants (recorded with psutil), never ``ray stop``, which stops every Ray
process on the machine.

Token authentication (on by default for new clusters since Ray 2.5x) is handled with a
fresh ``RAY_AUTH_TOKEN`` for each cluster, given to every node and driver in its
environment, so nothing is written to ``~/.ray/auth_token``.
"""

from __future__ import annotations

import json
import os
import secrets
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Optional

import pytest

# The Ray release these tests and the fleet are written against (python/tests and docs/fleet.md
# pin the same).
RAY_VERSION = "2.60.0"
PYARROW_VERSION = "26.0.1"
PSUTIL_VERSION = "7.2.2"

# How long a node may take to register, and a whole cluster to start, in seconds.
START_TIMEOUT_S = 90.0

# Each node's object store, bytes.
OBJECT_STORE_BYTES = 256 * 1024 * 1024


def fleet_tests_required() -> bool:
    """Whether the run asks for the fleet tests (``FRAME_AUDIT_FLEET_TESTS=1``, as CI's
    fleet step sets it): then a missing Ray, pyarrow, package, CLI or namespace tool fails
    the test, so that CI cannot pass a fleet test it never ran. Otherwise they skip (the
    package's own test run, in a venv without Ray, skips them)."""
    return os.environ.get("FRAME_AUDIT_FLEET_TESTS") == "1"


def require_ray():
    """Imports ray, psutil and pyarrow, or skips (fails when the fleet tests are required)."""
    try:
        import psutil  # noqa: F401
        import pyarrow  # noqa: F401
        import ray
    except ImportError as e:
        if fleet_tests_required():
            pytest.fail(
                f"FRAME_AUDIT_FLEET_TESTS=1 asks for the fleet tests, but {e.name} is not installed: "
                f"pip install 'ray[default]=={RAY_VERSION}' 'pyarrow=={PYARROW_VERSION}' "
                f"'psutil=={PSUTIL_VERSION}'",
                pytrace=False,
            )
        pytest.skip(f"the fleet tests need Ray, psutil and pyarrow ({e})")
    if ray.__version__ != RAY_VERSION:
        message = f"the fleet is pinned to Ray {RAY_VERSION}, found {ray.__version__}"
        if fleet_tests_required():
            pytest.fail(message, pytrace=False)
        pytest.skip(message)
    return ray


def require_namespace():
    """The loopback-only namespace needs ``unshare``, ``nsenter`` and ``ip`` and root."""
    missing = [t for t in ("unshare", "nsenter", "ip") if shutil.which(t) is None]
    reason = None
    if missing:
        reason = f"the loopback cluster needs {', '.join(missing)}"
    elif os.geteuid() != 0:
        reason = "the loopback cluster needs root, to make a network namespace"
    if reason:
        if fleet_tests_required():
            pytest.fail(reason, pytrace=False)
        pytest.skip(reason)


def _ray_bin() -> str:
    """The ``ray`` script beside the interpreter running the tests (the venv's)."""
    candidate = Path(sys.executable).parent / "ray"
    return str(candidate) if candidate.exists() else "ray"


class LoopbackCluster:
    """A head (no CPUs: it schedules, it audits nothing) and ``workers`` worker nodes of
    ``cpus_per_worker`` CPUs each, all in one loopback-only network namespace."""

    def __init__(self, workers: int = 2, cpus_per_worker: int = 1, extra_env: Optional[dict] = None):
        import psutil

        self._psutil = psutil
        self.token = secrets.token_hex(32)
        self.temp_dir = tempfile.mkdtemp(prefix="fa-ray-", dir="/tmp")
        self.env = dict(
            os.environ,
            RAY_AUTH_MODE="token",
            RAY_AUTH_TOKEN=self.token,
            RAY_USAGE_STATS_ENABLED="0",
        )
        self.env.update(extra_env or {})
        self.env.pop("RAY_ADDRESS", None)
        self.env.pop("RAY_AUTH_TOKEN_PATH", None)
        self._started: list[subprocess.Popen] = []
        self._nodes: list[subprocess.Popen] = []
        self._agent_ports: list[int] = []
        self._known: dict[int, object] = {}
        self._logs: list[Path] = []
        try:
            self._holder = subprocess.Popen(
                ["unshare", "--net", "sh", "-c", "ip link set lo up && exec sleep 3600"],
                start_new_session=True,
            )
            self._started.append(self._holder)
            self._wait_for_lo()
            self.gcs_port = 6379
            self.client_port = 10001
            self._start_node(
                "head",
                [
                    "--head",
                    f"--port={self.gcs_port}",
                    f"--ray-client-server-port={self.client_port}",
                    "--include-dashboard=false",
                    "--num-cpus=0",
                    f"--temp-dir={self.temp_dir}",
                ],
            )
            self._wait_for_nodes(1)
            # One node at a time: two raylets starting together in one session race for
            # their log and socket names, and one of them never registers.
            for i in range(workers):
                self._start_node(
                    f"worker{i}",
                    [f"--address=127.0.0.1:{self.gcs_port}", f"--num-cpus={cpus_per_worker}"],
                )
                self._wait_for_nodes(2 + i)
            self._wait_for_port(self.client_port)
            # Ray Client's server asks the head's runtime-env agent for each new driver,
            # with 5 retries in 3 s: a driver right after startup, on a loaded machine,
            # failed so ("Starting Ray client server failed"). Wait for every node's
            # runtime-env agent.
            for port in self._agent_ports:
                self._wait_for_port(port)
        except BaseException:
            self.stop()
            raise

    # Addresses a driver inside the namespace uses.
    @property
    def address(self) -> str:
        return f"127.0.0.1:{self.gcs_port}"

    @property
    def client_address(self) -> str:
        return f"ray://127.0.0.1:{self.client_port}"

    def command(self, argv: list[str]) -> list[str]:
        """``argv`` run inside the cluster's namespace (nsenter execs it: same pid)."""
        return ["nsenter", "-t", str(self._holder.pid), "-n", "--", *argv]

    def popen(self, argv: list[str], **kwargs) -> subprocess.Popen:
        """Starts a driver in the namespace; it is stopped with the cluster if still alive."""
        kwargs.setdefault("env", self.env)
        proc = subprocess.Popen(self.command(argv), start_new_session=True, **kwargs)
        self._started.append(proc)
        return proc

    def run(self, argv: list[str], timeout_s: float, **kwargs) -> subprocess.CompletedProcess:
        kwargs.setdefault("env", self.env)
        return subprocess.run(self.command(argv), timeout=timeout_s, **kwargs)

    def processes(self):
        """Every live process this cluster started, with its descendants."""
        found = {}
        for proc in self._started:
            try:
                p = self._psutil.Process(proc.pid)
                found[p.pid] = p
                for child in p.children(recursive=True):
                    found[child.pid] = child
            except self._psutil.NoSuchProcess:
                pass
        self._known.update(found)
        return list(found.values())

    def worker_running(self, task_title: str, timeout_s: float):
        """The worker process of this cluster whose title (Ray sets ``ray::<task name>``
        while it runs a task) contains ``task_title``, waiting up to ``timeout_s``."""
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            for p in self.processes():
                try:
                    title = " ".join(p.cmdline())
                    if title.startswith("ray::") and task_title in title:
                        return p
                except (self._psutil.NoSuchProcess, self._psutil.AccessDenied):
                    continue
            time.sleep(0.02)
        return None

    def nodes_alive(self) -> bool:
        """Whether the holder and every ``ray start`` this cluster ran still run."""
        return all(p.poll() is None for p in self._nodes + [self._holder])

    def log_tail(self, lines: int = 40) -> str:
        out = []
        for log in self._logs:
            try:
                text = log.read_text(errors="replace").splitlines()[-lines:]
            except OSError:
                continue
            out.append(f"--- {log.name}\n" + "\n".join(text))
        return "\n".join(out)

    def stop(self) -> None:
        """Kills exactly what this cluster started (SIGKILL: Ray's own SIGTERM path drains
        for up to 30 s), then removes its temporary directory."""
        procs = self.processes() + list(self._known.values())
        for p in procs:
            try:
                p.send_signal(signal.SIGKILL)
            except self._psutil.NoSuchProcess:
                pass
        self._psutil.wait_procs(procs, timeout=10)
        for proc in self._started:
            try:
                proc.wait(timeout=5)
            except subprocess.TimeoutExpired:
                pass
        self._started.clear()
        if not os.environ.get("FRAME_AUDIT_KEEP_RAY_LOGS"):
            shutil.rmtree(self.temp_dir, ignore_errors=True)

    def __enter__(self) -> "LoopbackCluster":
        return self

    def __exit__(self, *exc) -> None:
        self.stop()

    # -- starting

    def _start_node(self, name: str, args: list[str]) -> None:
        log = Path(self.temp_dir) / f"{name}.log"
        self._logs.append(log)
        # The namespace has its own ports, but the nodes share it: each node's agents get
        # their own (Ray's defaults would collide on the second node).
        base = 20000 + 10 * len(self._logs)
        self._agent_ports.append(base + 3)
        agents = [
            f"--dashboard-agent-listen-port={base}",
            f"--dashboard-agent-grpc-port={base + 1}",
            f"--metrics-export-port={base + 2}",
            f"--runtime-env-agent-port={base + 3}",
        ]
        proc = subprocess.Popen(
            self.command(
                [
                    _ray_bin(),
                    "start",
                    *args,
                    *agents,
                    "--node-ip-address=127.0.0.1",
                    # A small object store each: the results are small dicts, and three
                    # default stores (30 % of memory each) do not fit one machine.
                    f"--object-store-memory={OBJECT_STORE_BYTES}",
                    "--disable-usage-stats",
                    "--block",
                ]
            ),
            env=self.env,
            stdout=log.open("w"),
            stderr=subprocess.STDOUT,
            start_new_session=True,
        )
        self._started.append(proc)
        self._nodes.append(proc)

    def _in_namespace(self, code: str, timeout_s: float) -> subprocess.CompletedProcess:
        return self.run(
            [sys.executable, "-c", code], timeout_s=timeout_s, capture_output=True, text=True
        )

    def _wait_for_lo(self) -> None:
        deadline = time.monotonic() + 10
        while time.monotonic() < deadline:
            done = subprocess.run(
                self.command(["ip", "-o", "link", "show", "up"]), capture_output=True, text=True
            )
            if done.returncode == 0 and " lo:" in done.stdout:
                return
            time.sleep(0.05)
        raise RuntimeError("the cluster's network namespace did not come up")

    def _wait_for_port(self, port: int) -> None:
        code = (
            "import socket,sys,time\n"
            f"d=time.monotonic()+{START_TIMEOUT_S}\n"
            "while time.monotonic()<d:\n"
            "  try:\n"
            f"    socket.create_connection(('127.0.0.1',{port}),1).close(); sys.exit(0)\n"
            "  except OSError: time.sleep(0.1)\n"
            "sys.exit(1)\n"
        )
        done = self._in_namespace(code, START_TIMEOUT_S + 10)
        if done.returncode != 0:
            raise RuntimeError(f"port {port} never opened\n{self.log_tail()}")

    def _wait_for_nodes(self, count: int) -> None:
        code = (
            "import ray,sys,time\n"
            "ray.init(address='127.0.0.1:%d', logging_level='ERROR')\n"
            "d=time.monotonic()+%f\n"
            "while time.monotonic()<d:\n"
            "  if sum(n['Alive'] for n in ray.nodes())>=%d: sys.exit(0)\n"
            "  time.sleep(0.2)\n"
            "sys.exit(1)\n" % (self.gcs_port, START_TIMEOUT_S, count)
        )
        done = self._in_namespace(code, START_TIMEOUT_S + 30)
        if done.returncode != 0:
            raise RuntimeError(
                f"{count} nodes never registered: {done.stderr[-2000:]}\n{self.log_tail()}"
            )


def cluster_or_skip(workers: int = 2) -> LoopbackCluster:
    require_ray()
    require_namespace()
    require_frame_audit()
    return LoopbackCluster(workers=workers)


REPO = Path(__file__).resolve().parents[2]
# The fleet's wall-clock bound for one run of the tests, seconds.
RUN_TIMEOUT_S = 300.0


def require_frame_audit():
    try:
        import frame_audit.bag  # noqa: F401
    except ImportError as e:
        message = f"the frame_audit package is not installed ({e}): pip install ./python"
        if fleet_tests_required():
            pytest.fail(message, pytrace=False)
        pytest.skip(message)


def cli_binary() -> str:
    """The frame-audit CLI the fleet is compared with: ``FRAME_AUDIT_CLI`` (as for the
    package's tests), else the workspace's target directory (``CARGO_TARGET_DIR`` or
    ``target/``), debug then release."""
    explicit = os.environ.get("FRAME_AUDIT_CLI")
    if explicit:
        # Absolute: the tests run the CLI from other working directories.
        return str(Path(explicit).resolve())
    target = Path(os.environ.get("CARGO_TARGET_DIR", REPO / "target")).resolve()
    for profile in ("debug", "release"):
        candidate = target / profile / "frame-audit"
        if candidate.exists():
            return str(candidate)
    message = "no frame-audit binary: build it (cargo build -p frame-audit-cli) or set FRAME_AUDIT_CLI"
    if fleet_tests_required():
        pytest.fail(message, pytrace=False)
    pytest.skip(message)


def cli_report(paths: list[str], cwd: Path) -> tuple[dict, int]:
    """``frame-audit bag PATHS --json``: the report and the exit status."""
    done = subprocess.run(
        [cli_binary(), "bag", *paths, "--json"],
        cwd=cwd,
        capture_output=True,
        text=True,
        timeout=RUN_TIMEOUT_S,
    )
    assert done.returncode in (0, 1, 2), done.stderr
    return json.loads(done.stdout), done.returncode


def normalised(report: dict) -> str:
    """The report as canonical JSON text, without the fleet's own ``ray`` key."""
    return json.dumps({k: v for k, v in report.items() if k != "ray"}, sort_keys=True, indent=1)


def fleet_command(paths: list[str], *flags: str) -> list[str]:
    return [sys.executable, "-m", "frame_audit.fleet", *paths, *flags]
