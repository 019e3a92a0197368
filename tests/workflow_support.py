"""Helpers for the workflow tests: a plain copy of the workflow in a temporary folder, the
real ``snakemake`` command line, tiny campaign configs, and a minimal DevTools client.

The kernels are compiled once per test session. A copy's ``vsi`` is a different file to
numba (its cache is kept per source folder: ``__pycache__`` beside it, or a subfolder of
``NUMBA_CACHE_DIR`` named by a hash of the folder's absolute path), so each copy would
compile them cold again, a minute or more each. ``copy_workflow`` therefore gives every copy
the session's compiled kernels, as ``scripts/setup.sh`` leaves them in a clone: numba's index
and data files hold no path, and a cached kernel is used only where the source it was
compiled from is byte for byte the same (numba keeps a hash of the file in its index)."""

from __future__ import annotations

import atexit
import base64
import copy
import re
import functools
import json
import os
import shutil
import socket
import struct
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pandas as pd
import yaml

from vsi.cache import COMPILE_NOTICE as _NOTICE_FORMAT

PROJECT = Path(__file__).resolve().parents[1]
WORKFLOW_FILES = ("Snakefile", "config", "workflow", "profiles/default", "vsi")
# A few cases, few elements: the whole campaign runs in seconds once the kernels are cached.
TINY = {
    "campaign": "tiny",
    "sweep": {"entry_speed": [50.0, 100.0], "n_spans": [1, 2]},
    "batch_size": 2,
    "history_points_per_span": 20,
    "solver": {"elements_per_span": 4},
}
_TMP = Path(tempfile.mkdtemp(prefix="vsi-workflow-tests-"))
atexit.register(shutil.rmtree, _TMP, ignore_errors=True)
# what a process about to compile a kernel of vsi prints first (vsi.cache)
COMPILE_NOTICE = _NOTICE_FORMAT.split("{dir}")[0].rstrip()


def snakemake_exe() -> str:
    """The ``snakemake`` next to this interpreter (the project's venv), else the one on PATH."""
    local = Path(sys.executable).parent / "snakemake"
    return str(local) if local.exists() else (shutil.which("snakemake") or "snakemake")


@functools.cache
def session_kernels() -> dict[str, Path]:
    """The kernels of the project's vsi, compiled (or loaded) once per test session in this
    process: ``{source folder, relative to the project: folder of their cache files}``."""
    import vsi
    from numba.core.dispatcher import Dispatcher

    vsi.warm_cache()
    folders = {}
    for name, module in list(sys.modules.items()):
        if name != "vsi" and not name.startswith("vsi."):
            continue
        for obj in list(vars(module).values()):
            cache = getattr(obj, "_cache", None) if isinstance(obj, Dispatcher) else None
            if getattr(cache, "cache_path", None):
                source = Path(obj.py_func.__code__.co_filename).resolve().parent
                assert source.is_relative_to(PROJECT), (
                    f"the tests import vsi from {source}, not from {PROJECT}")
                folders[str(source.relative_to(PROJECT))] = Path(cache.cache_path)
    assert folders, "no cached kernel of vsi found"
    return folders


def kernel_cache(root: Path, folder: str, numba_cache: Path | None = None) -> Path:
    """Where numba keeps the kernels of ``root/folder``: its ``__pycache__``, or under
    ``numba_cache`` (NUMBA_CACHE_DIR) a subfolder named by numba from the folder's path."""
    if numba_cache is None:
        return root / folder / "__pycache__"
    from numba.core import caching

    locator = getattr(caching, "UserProvidedCacheLocator", None) or getattr(
        caching, "_UserProvidedCacheLocator")
    return Path(numba_cache) / locator.get_suitable_cache_subpath(
        str(root / folder / "__init__.py"))


def share_kernels(root: Path, numba_cache: Path | None = None) -> None:
    """Give the copy of vsi in ``root`` the session's compiled kernels, in its
    ``__pycache__`` or in ``numba_cache`` (for processes that run with that
    NUMBA_CACHE_DIR)."""
    for folder, source in session_kernels().items():
        target = kernel_cache(root, folder, numba_cache)
        target.mkdir(parents=True, exist_ok=True)
        for path in source.iterdir():
            if path.suffix in (".nbi", ".nbc"):
                shutil.copy2(path, target / path.name)


def forget_kernel(root: Path, kernel, numba_cache: Path | None = None) -> Path:
    """Remove the index of ``kernel`` (a numba dispatcher of vsi) from the cache of the copy
    in ``root``: the next process that needs it compiles it cold, and only it. The index
    removed."""
    code = kernel.py_func.__code__
    folder = str(Path(code.co_filename).resolve().parent.relative_to(PROJECT))
    pattern = f"{Path(code.co_filename).stem}.{kernel.py_func.__qualname__}-*.nbi"
    (index,) = kernel_cache(root, folder, numba_cache).glob(pattern)
    index.unlink()
    return index


def copy_workflow(dest: Path, compiled: bool = True) -> Path:
    """A plain copy of the workflow files (no ``.git``, no results) in ``dest``, with the
    session's compiled kernels in its ``vsi`` (``compiled`` False: none)."""
    dest.mkdir(parents=True, exist_ok=True)
    ignore = shutil.ignore_patterns("__pycache__", "*.pyc", ".snakemake", "results")
    for name in WORKFLOW_FILES:
        src = PROJECT / name
        if src.is_dir():
            shutil.copytree(src, dest / name, ignore=ignore, dirs_exist_ok=True)
        else:
            (dest / name).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(src, dest / name)
    if compiled:
        share_kernels(dest)
    return dest


def write_config(path: Path, config: dict) -> Path:
    path.write_text(yaml.safe_dump(config, sort_keys=False), encoding="utf-8")
    return path


def env(numba_cache: Path | None = None) -> dict:
    """The environment of a local run; ``numba_cache`` None: no NUMBA_CACHE_DIR, so that the
    jobs use the kernels beside the copy of vsi they import (``copy_workflow`` put them
    there)."""
    out = dict(os.environ)
    out.pop("NUMBA_CACHE_DIR", None)
    if numba_cache is not None:
        out["NUMBA_CACHE_DIR"] = str(numba_cache)
    # Snakemake's SLURM executor plugin runs `scontrol show config` (10 s time-out) whenever
    # snakemake starts; where the SLURM client is installed but no cluster is configured (CI
    # installs it for the cluster tests) that waits about 9 s for a controller, on every
    # command. These runs are local: an empty configuration file answers at once.
    if "SLURM_CONF" not in out and shutil.which("scontrol"):
        out["SLURM_CONF"] = os.devnull
    return out


def assert_compiled_nothing(workdir: Path) -> None:
    """No batch job of a campaign in ``workdir`` compiled a kernel: the jobs of a copy load
    the session's kernels, as a campaign after ``scripts/setup.sh`` does."""
    for log in (workdir / "results").glob("*/logs/run_batch/*.log"):
        assert COMPILE_NOTICE not in log.read_text(errors="replace"), (
            f"{log} compiled kernels that the session had compiled:\n{log.read_text()}")


def snakemake(workdir: Path, *args: str, timeout: float = 900, numba_cache=None,
              check: bool = True) -> subprocess.CompletedProcess:
    """Run the real ``snakemake`` command line in ``workdir``; with ``check``, it succeeds
    and (with the copy's own kernels, ``numba_cache`` None) its jobs compiled nothing."""
    proc = subprocess.run([snakemake_exe(), *args], cwd=workdir, env=env(numba_cache),
                          capture_output=True, text=True, timeout=timeout)
    if check and proc.returncode != 0:
        raise AssertionError(f"snakemake {' '.join(args)} failed ({proc.returncode}):\n"
                             f"{proc.stdout[-4000:]}\n{proc.stderr[-8000:]}")
    if check and numba_cache is None:
        assert_compiled_nothing(workdir)
    return proc


def run_campaign(name: str, config: dict, *args: str) -> Path:
    """Copy the workflow to a fresh folder, write ``config`` and run it; the folder."""
    work = copy_workflow(_TMP / name)
    write_config(work / "campaign.yaml", config)
    snakemake(work, "--cores", "2", "--configfile", "campaign.yaml", *args)
    return work


@functools.cache
def tiny_campaign() -> Path:
    """The tiny campaign, run once per test session (shared by several test modules)."""
    return run_campaign("tiny", TINY)


@functools.cache
def tiny_one_per_batch() -> Path:
    """The tiny campaign with one case per batch on one core, run once per test session."""
    work = copy_workflow(_TMP / "tiny-one-per-batch")
    write_config(work / "campaign.yaml", tiny(batch_size=1))
    snakemake(work, "--cores", "1", "--configfile", "campaign.yaml")
    return work


# Two HSLM trains at three speeds over two 20 m prestressed-concrete decks (15 t/m: f1 = 4 Hz,
# and a third of that mass), moving forces, with the resonance speeds in 150 ... 200 km/h:
# 14 cases, a few seconds with the kernels cached.
TRAINS = {
    "campaign": "trains",
    "motion": "prescribed",
    "train": "HSLM-A1",
    "track": "ballasted",
    "guideway": {"layout": "simply_supported", "span_length": 20.0, "n_spans": 1,
                 "EI": 1.5563e10, "EA": 1.0e10, "mass_per_length": 15000.0,
                 "damping_ratio": "eurocode", "deck": "prestressed_concrete"},
    "speeds_kmh": {"start": 150.0, "stop": 200.0, "step": 25.0},
    "resonances": True,
    "sweep": {"mass_per_length": [15000.0, 5000.0], "train": ["HSLM-A1", "HSLM-A10"]},
    "batch_size": 6,
    "history_points_per_span": 20,
}


@functools.cache
def train_campaign() -> Path:
    """The train campaign, run once per test session (shared by several test modules)."""
    return run_campaign("trains", TRAINS)


def train_config(base_changes: dict | None = None, **changes) -> dict:
    """The default config (``config/config.yaml``) with :data:`TRAINS`' keys, then
    ``base_changes`` (whole keys) and ``changes`` (dotted keys, ``guideway.deck=...``): a train
    campaign's config as the workflow merges it, for the validation tests."""
    project = Path(__file__).resolve().parents[1]
    base = yaml.safe_load((project / "config" / "config.yaml").read_text())
    out = {**base, **copy.deepcopy({k: v for k, v in TRAINS.items() if k != "guideway"})}
    out["guideway"] = {**base["guideway"], **copy.deepcopy(TRAINS["guideway"])}
    out.update(copy.deepcopy(base_changes or {}))
    for key, value in changes.items():
        node = out
        *parents, last = key.split(".")
        for p in parents:
            node = node[p]
        node[last] = value
    return out


def assert_refused(config: dict, schema: dict, words) -> None:
    """``config`` is refused by the campaign's validation with a message holding every one
    of ``words``."""
    import pytest

    from vsi.campaign import config as cc

    with pytest.raises(cc.ConfigError) as info:
        cc.validate(config, schema)
    text = str(info.value)
    missing = [w for w in words if w not in text]
    assert not missing, f"{missing} not in:\n{text}"


def tiny(**changes) -> dict:
    out = copy.deepcopy(TINY)
    out.update(changes)
    return out


def read_dataset(out: Path) -> dict[str, pd.DataFrame]:
    """cases, spans and histories of a campaign folder, in a canonical row order."""
    cases = pd.read_parquet(out / "cases.parquet")
    spans = pd.read_parquet(out / "spans.parquet")
    hist = pd.read_parquet(out / "histories")
    hist["n_spans"] = hist["n_spans"].astype("int64")
    hist = hist.sort_values(["case_id", "t"], kind="stable").reset_index(drop=True)
    return {"cases": cases, "spans": spans, "histories": hist}


# --- a minimal Chrome DevTools protocol client over a websocket (standard library only) ---

def chromium_exe() -> str | None:
    for name in ("chromium", "chromium-browser", "google-chrome", "chrome"):
        found = shutil.which(name)
        if found:
            return found
    return None


class DevTools:
    """One websocket connection to a page target of a headless chromium."""

    def __init__(self, ws_url: str, timeout: float = 30.0):
        rest = ws_url.split("://", 1)[1]
        hostport, path = rest.split("/", 1)
        host, port = hostport.split(":")
        self.sock = socket.create_connection((host, int(port)), timeout=timeout)
        key = base64.b64encode(os.urandom(16)).decode()
        self.sock.sendall((f"GET /{path} HTTP/1.1\r\nHost: {hostport}\r\nUpgrade: websocket\r\n"
                           f"Connection: Upgrade\r\nSec-WebSocket-Key: {key}\r\n"
                           "Sec-WebSocket-Version: 13\r\n\r\n").encode())
        reply = b""
        while b"\r\n\r\n" not in reply:
            reply += self.sock.recv(4096)
        if b" 101 " not in reply.split(b"\r\n", 1)[0]:
            raise RuntimeError(f"websocket handshake failed: {reply[:200]!r}")
        self._buffer = reply.split(b"\r\n\r\n", 1)[1]
        self._id = 0
        self.events: list[dict] = []

    def _recv_exact(self, n: int) -> bytes:
        while len(self._buffer) < n:
            chunk = self.sock.recv(1 << 16)
            if not chunk:
                raise ConnectionError("devtools socket closed")
            self._buffer += chunk
        out, self._buffer = self._buffer[:n], self._buffer[n:]
        return out

    def _send(self, text: str) -> None:
        data = text.encode()
        header = bytes([0x81])
        n = len(data)
        if n < 126:
            header += bytes([0x80 | n])
        elif n < 1 << 16:
            header += bytes([0x80 | 126]) + struct.pack(">H", n)
        else:
            header += bytes([0x80 | 127]) + struct.pack(">Q", n)
        mask = os.urandom(4)
        self.sock.sendall(header + mask + bytes(b ^ mask[i % 4] for i, b in enumerate(data)))

    def _recv_message(self) -> dict:
        payload = b""
        while True:
            b0, b1 = self._recv_exact(2)
            n = b1 & 0x7F
            if n == 126:
                n = struct.unpack(">H", self._recv_exact(2))[0]
            elif n == 127:
                n = struct.unpack(">Q", self._recv_exact(8))[0]
            payload += self._recv_exact(n)
            if b0 & 0x80:
                return json.loads(payload.decode())

    def call(self, method: str, **params) -> dict:
        self._id += 1
        self._send(json.dumps({"id": self._id, "method": method, "params": params}))
        while True:
            msg = self._recv_message()
            if msg.get("id") == self._id:
                if "error" in msg:
                    raise RuntimeError(f"{method}: {msg['error']}")
                return msg.get("result", {})
            self.events.append(msg)

    def wait_for(self, method: str, timeout: float = 30.0) -> dict:
        end = time.monotonic() + timeout
        for ev in self.events:
            if ev.get("method") == method:
                return ev
        while time.monotonic() < end:
            msg = self._recv_message()
            self.events.append(msg)
            if msg.get("method") == method:
                return msg
        raise TimeoutError(method)

    def close(self) -> None:
        self.sock.close()


def start_chromium(exe: str, profile_dir: Path) -> tuple[subprocess.Popen, str]:
    """Start headless chromium with a DevTools port; ``(process, browser websocket url)``.
    Its output goes to ``chromium.log`` next to the profile; stop it with ``stop_chromium``."""
    log = open(profile_dir.parent / f"{profile_dir.name}-chromium.log", "w")
    proc = subprocess.Popen(
        [exe, "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync",
         f"--user-data-dir={profile_dir}", "--remote-debugging-port=0",
         "--window-size=1280,2000", "about:blank"],
        stdout=log, stderr=log, start_new_session=True)
    proc.log_file = log
    port_file = profile_dir / "DevToolsActivePort"
    end = time.monotonic() + 60
    while time.monotonic() < end:
        if port_file.exists():
            lines = port_file.read_text().split()
            if len(lines) >= 2:
                return proc, f"ws://127.0.0.1:{lines[0]}{lines[1]}"
        if proc.poll() is not None:
            log.close()
            raise RuntimeError("chromium exited: "
                               + Path(log.name).read_text(errors="replace")[-2000:])
        time.sleep(0.1)
    stop_chromium(proc)
    raise TimeoutError("chromium did not open its DevTools port")


def stop_chromium(proc: subprocess.Popen) -> None:
    """Kill the browser started by ``start_chromium`` (its whole process group)."""
    try:
        os.killpg(proc.pid, 9)
    except ProcessLookupError:
        pass
    proc.wait(timeout=30)
    proc.log_file.close()


def report_table(path: Path) -> list[dict]:
    """Rows of the report's table of cases: ``{header: text, ..., "_class": row class}``."""
    from html.parser import HTMLParser

    class Table(HTMLParser):
        def __init__(self):
            super().__init__()
            self.inside, self.headers, self.rows, self.cell = False, [], [], None

        def handle_starttag(self, tag, attrs):
            attrs = dict(attrs)
            if tag == "table" and attrs.get("id") == "cases":
                self.inside = True
            elif self.inside and tag == "tr":
                self.rows.append({"_class": attrs.get("class") or "", "_cells": []})
            elif self.inside and tag in ("td", "th"):
                self.cell = ""

        def handle_data(self, data):
            if self.cell is not None:
                self.cell += data

        def handle_endtag(self, tag):
            if self.inside and tag in ("td", "th"):
                self.rows[-1]["_cells"].append(self.cell.strip())
                self.cell = None
            elif tag == "table":
                self.inside = False

    parser = Table()
    parser.feed(Path(path).read_text(encoding="utf-8"))
    header, *body = parser.rows
    return [{**dict(zip(header["_cells"], r["_cells"])), "_class": r["_class"]} for r in body]


def jobs_of(log: str, rule: str) -> dict[str, str]:
    """``{jobid: batch}`` of the ``rule`` jobs a snakemake log started."""
    out = {}
    for block in log.split(f"rule {rule}:")[1:]:
        block = block.split("\n[")[0]
        jobid = re.search(r"jobid: (\d+)", block)
        batch = re.search(r"batch=(\w+)", block)
        if jobid and batch:
            out[jobid.group(1)] = batch.group(1)
    return out


def finished_batches(log: str) -> set[str]:
    """Batches whose ``run_batch`` job the log reports finished."""
    started = jobs_of(log, "run_batch")
    done = re.findall(r"Finished jobid: (\d+) \(Rule: run_batch\)", log)
    return {started[j] for j in done if j in started}


def session_alive(sid: int) -> list[int]:
    """Live (non-zombie) processes of session ``sid``."""
    alive = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(fields[3]) == sid and fields[0] != "Z":
            alive.append(int(stat.parent.name))
    return alive


def assert_same_data(a: dict, b: dict) -> None:
    """Two campaign datasets equal row for row, wall times apart."""
    from pandas.testing import assert_frame_equal

    assert_frame_equal(a["cases"].drop(columns="wall_time_s"),
                       b["cases"].drop(columns="wall_time_s"), check_exact=True)
    assert_frame_equal(a["spans"], b["spans"], check_exact=True)
    assert_frame_equal(a["histories"], b["histories"], check_exact=True)
