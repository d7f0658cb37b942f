"""Worker processes that die with their driver, even when the driver is killed with ``kill -9``.

Two mechanisms, both set up in each worker's initialiser:

* **a watchdog thread on the driver's pid**: every :data:`WATCH_INTERVAL_S` it compares the
  driver's process start time (``/proc/<pid>/stat``) with the one the driver had when it created
  the pool (passed to the worker, so a driver that died before the worker started is noticed at
  once, and a recycled pid is not mistaken for the driver); when they differ the worker exits.
  The watchdog is on the driver, not on the worker's parent: under ``forkserver`` the parent is
  the fork server, which itself lives until its children are gone.
* **the parent-death signal** (Linux ``prctl(PR_SET_PDEATHSIG, SIGKILL)``): the kernel kills the
  worker when its parent (the fork server, or the driver under ``spawn``) dies. The fork server
  has it too, on the driver (armed by :mod:`bipedlab.parallel._forkserver_preload`, which the
  fork server imports at its start), so a worker stuck in compiled code holding the GIL (where
  its watchdog thread cannot run) still dies: driver dies, the kernel kills the fork server,
  then its workers.

The multiprocessing resource tracker then exits by itself when the last holder of its pipe (the
driver, the fork server, the workers) is gone.
"""

from __future__ import annotations

import ctypes
import os
import signal
import sys
import threading
import time

#: How often a worker checks that its driver is alive [s].
WATCH_INTERVAL_S = 0.2
#: Environment variable holding ``"<driver pid>:<driver start time>"`` for the fork server.
DRIVER_ENV = "BIPEDLAB_PARALLEL_DRIVER"

_PR_SET_PDEATHSIG = 1


def process_token(pid: int) -> str | None:
    """Start time of a live process (Linux ``/proc``), ``""`` where unknown, ``None`` if dead."""
    try:
        with open(f"/proc/{pid}/stat") as f:
            fields = f.read().rsplit(")", 1)[1].split()
        return None if fields[0] in ("Z", "X") else fields[19]  # state, starttime
    except FileNotFoundError:
        return None
    except (OSError, IndexError):
        try:
            os.kill(pid, 0)
        except ProcessLookupError:
            return None
        except PermissionError:
            pass
        return ""


def set_parent_death_signal(sig: int = signal.SIGKILL) -> bool:
    """Ask the kernel to send ``sig`` to this process when its parent dies (Linux only).

    Returns:
        Whether it was set. If the parent died before the call, this process exits at once.
    """
    if not sys.platform.startswith("linux"):
        return False
    parent = os.getppid()
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        if libc.prctl(_PR_SET_PDEATHSIG, int(sig), 0, 0, 0) != 0:
            return False
    except (OSError, AttributeError):
        return False
    if os.getppid() != parent:  # the parent died before the signal was armed
        os._exit(0)
    return True


def _watch(driver: int, token: str | None, interval: float) -> None:
    while True:
        if process_token(driver) != token:
            os._exit(0)
        time.sleep(interval)


def watch_driver(driver: int, token: str | None, *, interval: float = WATCH_INTERVAL_S) -> None:
    """Exit this process as soon as process ``driver`` (started at ``token``) is gone.

    Args:
        driver: The driver's pid.
        token: :func:`process_token` of the driver, taken *by the driver* (so a driver that is
            already dead is noticed).
        interval: Check period [s].
    """
    if token is None or process_token(driver) != token:
        os._exit(0)
    threading.Thread(
        target=_watch, args=(driver, token, interval), name="bipedlab-driver-watch", daemon=True
    ).start()


def driver_environment() -> str:
    """``"<pid>:<start time>"`` of this process, for :data:`DRIVER_ENV`."""
    return f"{os.getpid()}:{process_token(os.getpid()) or ''}"


def arm_from_environment() -> None:
    """In a child of the driver (the fork server): die with the driver named in :data:`DRIVER_ENV`."""
    value = os.environ.get(DRIVER_ENV, "")
    pid, _, token = value.partition(":")
    if not pid.isdigit():
        return
    set_parent_death_signal()
    now = process_token(int(pid))
    if now is None or (token and now != token):
        os._exit(0)  # the driver died before the signal was armed


def init_worker(driver: int, token: str | None) -> None:
    """Initialiser of a pool worker: ignore Ctrl-C (the driver's), die with the driver."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    set_parent_death_signal()
    watch_driver(driver, token)
