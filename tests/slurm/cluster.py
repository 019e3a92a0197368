"""Start and stop a single-node SLURM cluster (munged, slurmctld, slurmd) for the tests.

Usage::

    python tests/slurm/cluster.py start [--dir DIR]   # prints the SLURM_CONF line
    python tests/slurm/cluster.py status [--dir DIR]
    python tests/slurm/cluster.py stop [--dir DIR]

or, from Python (the pytest fixture), ``start()`` / ``stop()``.

Every file of the cluster (configuration, state, spool, pid and log files) lives under one
directory, ``$VSI_SLURM_DIR`` or ``<tempdir>/vsi-slurm``. The daemons are stopped through
their pid files, never by name; a ``munged`` that was already running is reused and left
running. ``slurmd`` runs "configless" (it fetches the configuration from ``slurmctld``),
so clients and job steps find the configuration without ``SLURM_CONF``. Needs root and
Debian's ``slurmctld``, ``slurmd``, ``slurm-client`` and ``munge`` packages.
"""

from __future__ import annotations

import argparse
import os
import shutil
import signal
import socket
import string
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

TEMPLATE = Path(__file__).with_name("slurm.conf.in")
SBIN = ("/usr/sbin", "/usr/local/sbin")
DAEMONS = ("munged", "slurmctld", "slurmd")
CLIENTS = ("sinfo", "sbatch", "squeue", "scontrol", "scancel", "munge", "unmunge")
MUNGE_RUN_DIR = Path("/run/munge")
MUNGE_KEY = Path("/etc/munge/munge.key")


class ClusterError(RuntimeError):
    """The cluster could not be started or stopped; the message carries the log tails."""


@dataclass(frozen=True)
class Cluster:
    """A running single-node cluster.

    Attributes
    ----------
    state_dir : Path
        Directory holding every file of the cluster.
    conf : Path
        The generated ``slurm.conf``.
    node : str
        Name of the only node (the short host name).
    cpus : int
        CPUs that SLURM may allocate on the node.
    partition : str
        Name of the default partition.
    """

    state_dir: Path
    conf: Path
    node: str
    cpus: int
    partition: str = "debug"

    def env(self, base: dict[str, str] | None = None) -> dict[str, str]:
        """Environment for client commands (``sbatch``, ``snakemake --executor slurm``)."""
        env = dict(os.environ if base is None else base)
        env["SLURM_CONF"] = str(self.conf)
        return env


def default_state_dir() -> Path:
    """``$VSI_SLURM_DIR``, else ``vsi-slurm`` in the temporary directory."""
    return Path(os.environ.get("VSI_SLURM_DIR") or Path(tempfile.gettempdir()) / "vsi-slurm")


def _which(name: str) -> str | None:
    path = os.pathsep.join([os.environ.get("PATH", ""), *SBIN])
    return shutil.which(name, path=path)


def unavailable_reason() -> str | None:
    """Why no cluster can be started here, or None if it can."""
    missing = [name for name in DAEMONS + CLIENTS if _which(name) is None]
    if missing:
        return (
            "SLURM/munge programs not found: "
            + ", ".join(missing)
            + " (apt-get install slurmctld slurmd slurm-client munge)"
        )
    if os.geteuid() != 0:
        return "starting slurmctld/slurmd/munged needs root"
    if not MUNGE_KEY.exists():
        return f"no munge key at {MUNGE_KEY} (the munge package creates it)"
    return None


def _pid_alive(pid_file: Path, comm: str) -> int | None:
    """The pid in ``pid_file`` if that process is alive and is ``comm``, else None."""
    try:
        pid = int(pid_file.read_text().split()[0])
        # Guards against a stale pid file whose pid now belongs to another program.
        if Path(f"/proc/{pid}/comm").read_text().strip() != comm:
            return None
    except (OSError, ValueError, IndexError):
        return None
    return pid


def _tail(path: Path, n: int = 15) -> str:
    try:
        lines = path.read_text(errors="replace").splitlines()[-n:]
    except OSError:
        return f"  ({path.name}: no log)"
    return "\n".join(f"  {path.name}: {line}" for line in lines)


def _run(cmd: list[str], **kwargs) -> subprocess.CompletedProcess:
    return subprocess.run(cmd, capture_output=True, text=True, timeout=60, **kwargs)


def _munge_works() -> bool:
    try:
        cred = _run([_which("munge"), "-n"])
        if cred.returncode != 0:
            return False
        return _run([_which("unmunge")], input=cred.stdout).returncode == 0
    except (OSError, subprocess.TimeoutExpired):
        return False


def _start_munged(state_dir: Path, timeout: float) -> None:
    if _munge_works():
        return
    MUNGE_RUN_DIR.mkdir(parents=True, exist_ok=True)
    shutil.chown(MUNGE_RUN_DIR, "munge", "munge")
    proc = _run([_which("munged")], user="munge", group="munge")
    if proc.returncode != 0:
        raise ClusterError(f"munged failed to start: {proc.stderr.strip()}")
    deadline = time.monotonic() + timeout
    while not _munge_works():
        if time.monotonic() > deadline:
            raise ClusterError("munged started but munge -n | unmunge does not work")
        time.sleep(0.2)
    pid = _pid_alive(MUNGE_RUN_DIR / "munged.pid", "munged")
    if pid is not None:
        # Only a munged recorded here is stopped by stop(); a pre-existing one is left alone.
        (state_dir / "munged.owned").write_text(f"{pid}\n")


def _node_hardware() -> tuple[str, str, int]:
    """Node name, the hardware part of its NodeName line, and its CPU count (``slurmd -C``)."""
    proc = _run([_which("slurmd"), "-C"])
    if proc.returncode != 0:
        raise ClusterError(f"slurmd -C failed: {proc.stderr.strip()}")
    fields = proc.stdout.splitlines()[0].split()
    hardware = [f for f in fields if not f.startswith(("NodeName=", "UpTime="))]
    node = socket.gethostname().split(".")[0]
    cpus = next(int(f.split("=")[1]) for f in hardware if f.startswith("CPUs="))
    return node, " ".join(hardware), cpus


def _write_conf(state_dir: Path) -> tuple[Path, str, int]:
    node, hardware, cpus = _node_hardware()
    ctld_port = int(os.environ.get("VSI_SLURM_PORT", "6817"))
    text = string.Template(TEMPLATE.read_text()).substitute(
        node=node,
        hardware=hardware,
        state_dir=state_dir,
        ctld_port=ctld_port,
        slurmd_port=ctld_port + 1,
    )
    conf = state_dir / "slurm.conf"
    conf.write_text(text)
    return conf, node, cpus


def _read_conf(conf: Path) -> tuple[str, int, int]:
    """Node name, CPU count and slurmctld port of a generated ``slurm.conf``."""
    node, cpus, port = "", 0, 6817
    for line in conf.read_text().splitlines():
        if line.startswith("NodeName="):
            for f in line.split():
                key, _, value = f.partition("=")
                if key == "NodeName":
                    node = value
                elif key == "CPUs":
                    cpus = int(value)
        elif line.startswith("SlurmctldPort="):
            port = int(line.split("=")[1])
    return node, cpus, port


def _node_state(conf: Path) -> str:
    env = dict(os.environ, SLURM_CONF=str(conf))
    try:
        proc = _run([_which("sinfo"), "-h", "-o", "%t"], env=env)
    except subprocess.TimeoutExpired:
        return "timeout"
    return proc.stdout.strip() if proc.returncode == 0 else "unreachable"


def _wait_idle(state_dir: Path, conf: Path, timeout: float) -> None:
    deadline = time.monotonic() + timeout
    state = _node_state(conf)
    while state not in ("idle", "mix", "alloc"):
        if time.monotonic() > deadline:
            raise ClusterError(
                f"node not idle after {timeout:.0f} s (sinfo says {state!r}):\n"
                + _tail(state_dir / "slurmctld.log")
                + "\n"
                + _tail(state_dir / "slurmd.log")
            )
        time.sleep(0.5)
        state = _node_state(conf)


def _running(state_dir: Path) -> dict[str, int | None]:
    return {
        "slurmctld": _pid_alive(state_dir / "slurmctld.pid", "slurmctld"),
        "slurmd": _pid_alive(state_dir / "slurmd.pid", "slurmd"),
    }


def is_running(state_dir: Path | None = None) -> bool:
    """Whether slurmctld and slurmd of the cluster in ``state_dir`` both run."""
    return all(_running(Path(state_dir or default_state_dir()).resolve()).values())


def start(state_dir: Path | None = None, timeout: float = 60.0) -> Cluster:
    """Start the cluster (or reuse it if it already runs) and wait until the node is idle.

    Parameters
    ----------
    state_dir : Path, optional
        Directory for every file of the cluster; default ``default_state_dir()``.
    timeout : float
        Seconds to wait for each daemon and for the node to become idle.

    Returns
    -------
    Cluster
    """
    reason = unavailable_reason()
    if reason:
        raise ClusterError(reason)
    state_dir = Path(state_dir or default_state_dir()).resolve()
    state_dir.mkdir(parents=True, exist_ok=True)
    conf = state_dir / "slurm.conf"
    running = _running(state_dir)
    if all(running.values()) and conf.exists():
        node, cpus, _ = _read_conf(conf)
        _wait_idle(state_dir, conf, timeout)
        return Cluster(state_dir, conf, node, cpus)
    stop(state_dir)  # a half-running cluster is restarted from a clean state
    for sub in ("ctld-state", "slurmd-spool"):
        shutil.rmtree(state_dir / sub, ignore_errors=True)
        (state_dir / sub).mkdir()
    for log in ("slurmctld.log", "slurmd.log"):
        (state_dir / log).unlink(missing_ok=True)
    conf, node, cpus = _write_conf(state_dir)
    _, _, port = _read_conf(conf)

    _start_munged(state_dir, timeout)
    env = dict(os.environ, SLURM_CONF=str(conf))
    steps = [
        ("slurmctld", [_which("slurmctld")], env),
        # Configless: slurmd fetches slurm.conf from slurmctld and caches it for the
        # clients and job steps on this node.
        ("slurmd", [_which("slurmd"), "--conf-server", f"127.0.0.1:{port}", "-N", node], None),
    ]
    for name, cmd, cmd_env in steps:
        proc = _run(cmd, env=cmd_env or {k: v for k, v in env.items() if k != "SLURM_CONF"})
        deadline = time.monotonic() + timeout
        while _pid_alive(state_dir / f"{name}.pid", name) is None:
            if proc.returncode != 0 or time.monotonic() > deadline:
                raise ClusterError(
                    f"{name} did not start (exit {proc.returncode}): {proc.stderr.strip()}\n"
                    + _tail(state_dir / f"{name}.log")
                )
            time.sleep(0.2)
    _wait_idle(state_dir, conf, timeout)
    return Cluster(state_dir, conf, node, cpus)


def _terminate(pid: int, comm: str, timeout: float) -> None:
    try:
        os.kill(pid, signal.SIGTERM)
    except ProcessLookupError:
        return
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        try:
            if Path(f"/proc/{pid}/comm").read_text().strip() != comm:
                return
        except OSError:
            return
        time.sleep(0.1)
    try:
        os.kill(pid, signal.SIGKILL)
    except ProcessLookupError:
        pass


def stop(state_dir: Path | None = None, timeout: float = 15.0) -> None:
    """Stop slurmd, slurmctld and a munged started by ``start()``, by their pid files.

    Safe to call when nothing runs or the pid files are stale.
    """
    state_dir = Path(state_dir or default_state_dir()).resolve()
    for name in ("slurmd", "slurmctld"):
        pid_file = state_dir / f"{name}.pid"
        pid = _pid_alive(pid_file, name)
        if pid is not None:
            _terminate(pid, name, timeout)
        pid_file.unlink(missing_ok=True)
    owned = state_dir / "munged.owned"
    if owned.exists():
        pid = _pid_alive(owned, "munged")
        # Only if the system pid file still names the munged we started.
        if pid is not None and pid == _pid_alive(MUNGE_RUN_DIR / "munged.pid", "munged"):
            _terminate(pid, "munged", timeout)
        owned.unlink(missing_ok=True)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("action", choices=("start", "stop", "status"))
    parser.add_argument("--dir", type=Path, default=None, help="state directory")
    parser.add_argument("--timeout", type=float, default=60.0, help="seconds per wait")
    args = parser.parse_args(argv)
    try:
        if args.action == "start":
            cluster = start(args.dir, args.timeout)
            print(f"export SLURM_CONF={cluster.conf}  # node {cluster.node}, {cluster.cpus} CPUs")
        elif args.action == "stop":
            stop(args.dir, args.timeout)
        else:
            state_dir = Path(args.dir or default_state_dir()).resolve()
            running = _running(state_dir)
            for name, pid in running.items():
                print(f"{name}: {'pid ' + str(pid) if pid else 'not running'}")
            if all(running.values()):
                print(f"node: {_node_state(state_dir / 'slurm.conf')}")
            return 0 if all(running.values()) else 1
    except ClusterError as err:
        print(f"error: {err}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
