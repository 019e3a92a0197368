"""One running campaign per folder: an exclusive kernel lock (``flock``) on
``results/<campaign>/.lock``, held by the main Snakemake process for its lifetime.

Snakemake's own lock is a file that a killed run leaves behind, so that rerunning the same
command fails until ``--unlock``; a kernel lock is released whenever its process ends,
SIGKILL included. The workflow's default profile therefore sets ``nolock`` and takes this
lock when it starts executing.
"""

from __future__ import annotations

import fcntl
import os
from pathlib import Path


class CampaignBusy(RuntimeError):
    """Another process holds the campaign's lock."""


def hold(folder: str | os.PathLike):
    """Take the lock of ``folder``; keep the returned file open for as long as it must hold."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    fh = open(folder / ".lock", "a+", encoding="utf-8")
    try:
        fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        fh.seek(0)
        owner = fh.read().strip() or "unknown"
        fh.close()
        raise CampaignBusy(f"another snakemake run (pid {owner}) is working on {folder}/; "
                           "wait for it to finish or stop it") from None
    fh.seek(0)
    fh.truncate()
    fh.write(f"{os.getpid()}\n")
    fh.flush()
    return fh
