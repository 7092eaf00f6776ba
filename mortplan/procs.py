"""Subprocess calls with time and memory limits: the one place mortplan starts, watches and kills processes.

Two sides, as in Fast Downward's ``driver/call.py``:

* the parent calls :func:`run`: the command starts in a new session (its own process group),
  its stdout and stderr go to one log file, and at the time limit the *whole group* is killed,
  so an engine's own subprocesses (Fast Downward's search binary) die with it. The group is
  killed on every way out of :func:`run` (a normal exit, the limit, Ctrl-C), so no grandchild
  outlives the call. A process group is not enough on its own: unified-planning starts every
  PDDL engine with ``start_new_session=True``, out of the group, and a killed child used to
  leave a silent engine search running for minutes (SymK and ENHSP in 300 s frontier runs). So
  every run also marks its child's environment with a token (:data:`RUN_ENV`, inherited by all
  it starts, whatever session) and kills every live process carrying it (:func:`kill_marked`,
  through ``/proc`` on Linux). A memory cap is an address-space limit set by ``/bin/sh -c 'ulimit -v'``
  before the command is exec'ed: it holds from the command's first instruction and every
  process it starts inherits it (no ``preexec_fn``, which is unsafe in a threaded parent such
  as the sweep's thread pool or a Dask worker).
* the child calls :func:`die_with_parent` first thing: when the process that started it dies
  (killed, crashed), it takes its own process group and every process carrying its token
  down, so nothing is ever orphaned. On Linux
  this is the parent-death signal (``prctl``), delivered even while the child is deep inside a
  C call; elsewhere a thread polls the parent pid. A child whose parent died before it got this
  far notices at once (:data:`PARENT_ENV` holds the pid it expects).

The parent-death signal fires when the *thread* that started the child ends; :func:`run` waits
for the child in that thread, so the signal means what it says.

>>> import sys, tempfile, os
>>> with tempfile.TemporaryDirectory() as d:
...     done = run([sys.executable, "-c", "print('hello')"], log=os.path.join(d, "log"), timeout=30)
>>> done.returncode, done.timed_out, done.tail
(0, False, 'hello')
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import threading
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

#: environment variable :func:`run` sets for the child: the pid of the process that started it
PARENT_ENV = "MORTPLAN_PARENT_PID"
#: environment variable :func:`run` sets for the child: the tokens of every run it is inside,
#: ``:``-separated, outermost first (a run inside a run's child appends its own)
RUN_ENV = "MORTPLAN_RUN"

#: how long to wait for a killed process group's leader to be reaped
_REAP_S = 5.0
#: how often the non-Linux fallback looks at the parent pid
_POLL_S = 0.5


@dataclass(frozen=True)
class Finished:
    """How a child ended: its exit code (None when killed at the limit), wall time, and log tail."""

    returncode: int | None
    timed_out: bool
    wall_s: float
    #: the last non-empty line of its log, on one line ("" when the log is empty)
    tail: str

    def how(self) -> str:
        """``exit code 3``, ``signal SIGKILL`` or ``killed at the time limit``."""
        if self.timed_out or self.returncode is None:
            return "killed at the time limit"
        if self.returncode < 0:
            try:
                return f"signal {signal.Signals(-self.returncode).name}"
            except ValueError:
                return f"signal {-self.returncode}"
        return f"exit code {self.returncode}"


def one_line(text: str, limit: int = 300) -> str:
    """``text`` squeezed onto one line of at most ``limit`` characters.

    >>> one_line("Traceback:\\n  boom\\n", 12)
    'Traceback...'
    """
    s = " ".join(str(text).split())
    return s if len(s) <= limit else s[: limit - 3] + "..."


def log_tail(path: str | os.PathLike[str], limit: int = 300) -> str:
    """The last non-empty line of the file at ``path``, on one line; "" if it is empty or unreadable."""
    try:
        text = Path(path).read_text(encoding="utf-8", errors="replace")
    except OSError:
        return ""
    lines = [ln for ln in text.splitlines() if ln.strip()]
    return one_line(lines[-1], limit) if lines else ""


def kill_group(proc: subprocess.Popen[bytes]) -> None:
    """SIGKILL the process group ``proc`` leads (it was started by :func:`run`, in its own session)."""
    try:
        if hasattr(os, "killpg"):
            os.killpg(proc.pid, signal.SIGKILL)
        else:  # pragma: no cover - not POSIX
            proc.kill()
    except (ProcessLookupError, PermissionError):
        pass  # the group is gone already


def marked(token: str) -> list[int]:
    """Pids of the live processes (other than this one) whose :data:`RUN_ENV` contains ``token``.

    Read from ``/proc/PID/environ``; where there is no ``/proc`` (not Linux) the list is empty and
    the process group is the only net. Zombies have an empty environment, so they never match.
    """
    me = os.getpid()
    try:
        entries = os.listdir("/proc")
    except OSError:
        return []
    prefix = RUN_ENV.encode() + b"="
    found = []
    for entry in entries:
        if not entry.isdigit() or int(entry) == me:
            continue
        try:
            with open(f"/proc/{entry}/environ", "rb") as f:
                env = f.read()
        except OSError:
            continue  # gone, or not ours
        for var in env.split(b"\0"):
            if var.startswith(prefix) and token in var[len(prefix) :].decode(errors="replace").split(":"):
                found.append(int(entry))
                break
    return found


def kill_marked(token: str, rounds: int = 5) -> None:
    """SIGKILL every process carrying ``token``, again until none is left (one may fork meanwhile)."""
    for _ in range(rounds):
        pids = marked(token)
        if not pids:
            return
        for pid in pids:
            try:
                os.kill(pid, signal.SIGKILL)
            except (ProcessLookupError, PermissionError):
                pass
        time.sleep(0.02)


def _token() -> str:
    return f"{os.getpid()}-{time.monotonic_ns()}-{os.urandom(4).hex()}"


def _capped(cmd: Sequence[str], memory_mb: int | None) -> list[str]:
    if memory_mb is None:
        return list(cmd)
    if memory_mb <= 0:
        raise ValueError(f"memory_mb: expected a positive number of MiB, got {memory_mb}")
    # sh -c SCRIPT $0 $@: the limit in KiB is $0, the command is "$@"; exec keeps the pid
    return ["/bin/sh", "-c", 'ulimit -v "$0" && exec "$@"', str(int(memory_mb) * 1024), *cmd]


def run(
    cmd: Sequence[str],
    *,
    log: str | os.PathLike[str],
    timeout: float | None = None,
    memory_mb: int | None = None,
    cwd: str | os.PathLike[str] | None = None,
    env: dict[str, str] | None = None,
    on_start: Callable[[subprocess.Popen[bytes]], None] | None = None,
) -> Finished:
    """Run ``cmd`` in its own process group; at ``timeout`` seconds (None: no limit) kill the whole group.

    stdout and stderr go to the file ``log`` (created or truncated). ``env`` adds to the inherited
    environment, and :data:`PARENT_ENV` is set to this process's pid. ``memory_mb`` caps the
    address space of the command and of everything it starts. ``on_start`` receives the process
    as soon as it exists (a caller that may be interrupted keeps it to kill it). Never raises for
    the child's failures; an exception in the caller (Ctrl-C) kills the group and propagates.
    """
    token = _token()
    outer = os.environ.get(RUN_ENV)
    full_env = {
        **os.environ,
        **(env or {}),
        PARENT_ENV: str(os.getpid()),
        RUN_ENV: f"{outer}:{token}" if outer else token,
    }
    t0 = time.monotonic()
    timed_out = False
    with open(log, "wb") as out:
        proc = subprocess.Popen(
            _capped(cmd, memory_mb),
            cwd=cwd,
            stdin=subprocess.DEVNULL,
            stdout=out,
            stderr=subprocess.STDOUT,
            env=full_env,
            start_new_session=True,
        )
        try:
            if on_start is not None:
                on_start(proc)
            try:
                proc.wait(timeout=timeout)
            except subprocess.TimeoutExpired:
                timed_out = True
        finally:
            kill_group(proc)  # the limit, Ctrl-C, or leftovers of a child that exited
            kill_marked(token)  # what left the group (a new session), wherever it went
            try:
                proc.wait(timeout=_REAP_S)
            except subprocess.TimeoutExpired:
                pass
    wall = time.monotonic() - t0
    return Finished(None if timed_out else proc.returncode, timed_out, wall, log_tail(log))


def expected_parent() -> int:
    """The pid of the process that started this one (:data:`PARENT_ENV`, else the current parent)."""
    try:
        return int(os.environ[PARENT_ENV])
    except (KeyError, ValueError):
        return os.getppid()


def orphaned() -> bool:
    """True when the process that started this one is gone."""
    return os.getppid() != expected_parent()


def die_with_parent(cleanup: Callable[[], None] | None = None) -> None:
    """Child side: when the parent dies, run ``cleanup`` and SIGKILL this process's group.

    Call it first thing in the child's main thread. ``cleanup`` (e.g. removing a scratch folder
    the dead parent can no longer remove) must be quick and must not raise. The group is killed
    only when this process leads it (it was started by :func:`run`); otherwise just this process
    ends, so a child run by hand from a shell never takes the shell's job down. Processes that
    left the group but carry this run's token (:data:`RUN_ENV`) are killed too.
    """

    def end(*_: object) -> None:
        if cleanup is not None:
            cleanup()
        tokens = os.environ.get(RUN_ENV, "").split(":")
        if tokens[-1] and os.getpgrp() == os.getpid():
            kill_marked(tokens[-1])
        if hasattr(os, "killpg") and os.getpgrp() == os.getpid():
            os.killpg(os.getpgrp(), signal.SIGKILL)
        os._exit(1)

    if sys.platform.startswith("linux"):
        import ctypes

        signal.signal(signal.SIGTERM, end)
        ctypes.CDLL(None).prctl(1, int(signal.SIGTERM))  # PR_SET_PDEATHSIG: SIGTERM when the parent dies
    else:  # pragma: no cover - exercised on macOS only

        def watch() -> None:
            while True:
                time.sleep(_POLL_S)
                if orphaned():
                    end()

        threading.Thread(target=watch, name="mortplan-parent-watch", daemon=True).start()
    if orphaned():  # the parent died before the signal was armed
        end()
