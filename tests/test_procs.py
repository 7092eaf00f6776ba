"""mortplan.procs on its own: children (and grandchildren) killed at the limit, children that die
with a killed parent, the memory cap, exit codes and the log tail."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest
from proc_support import wait_dead

from mortplan import procs

ROOT = str(Path(__file__).resolve().parents[1])


def _py(code: str) -> list[str]:
    return [sys.executable, "-c", textwrap.dedent(code)]


def test_a_hanging_child_and_its_grandchild_are_killed_at_the_limit(tmp_path):
    pidfile = tmp_path / "pids"
    child = _py(
        f"""
        import os, subprocess, sys, time
        g = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(120)"])
        open({str(pidfile)!r}, "w").write(f"{{os.getpid()}} {{g.pid}}")
        print("started", flush=True)
        time.sleep(120)
        """
    )
    t0 = time.monotonic()
    done = procs.run(child, log=tmp_path / "log", timeout=1.0)
    took = time.monotonic() - t0
    assert done.timed_out and done.returncode is None and done.how() == "killed at the time limit"
    assert 1.0 <= done.wall_s <= took < 4.0, (done.wall_s, took)
    assert done.tail == "started"
    pid, grandchild = map(int, pidfile.read_text().split())
    assert wait_dead(pid, grandchild), "a process outlived the time limit"


def test_leftover_grandchildren_die_when_the_child_exits(tmp_path):
    """A child that exits normally but leaves a process behind: the group is killed on the way out."""
    pidfile = tmp_path / "pid"
    child = _py(
        f"""
        import subprocess, sys
        g = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(120)"])
        open({str(pidfile)!r}, "w").write(str(g.pid))
        """
    )
    done = procs.run(child, log=tmp_path / "log", timeout=30)
    assert done.returncode == 0 and not done.timed_out
    assert wait_dead(int(pidfile.read_text()))


@pytest.mark.parametrize(
    "code, how",
    [
        ("import sys; sys.exit(3)", "exit code 3"),
        ("import os, signal; os.kill(os.getpid(), signal.SIGSEGV)", "signal SIGSEGV"),
    ],
)
def test_exit_codes_and_signals_are_described(tmp_path, code, how):
    done = procs.run(_py(code), log=tmp_path / "log", timeout=30)
    assert not done.timed_out and done.how() == how


def test_the_log_tail_is_the_last_non_empty_line_of_stdout_and_stderr(tmp_path):
    code = "import sys; print('one'); sys.stderr.write('Traceback:\\n   two  words  \\n\\n'); sys.exit(1)"
    done = procs.run(_py(code), log=tmp_path / "log", timeout=30)
    assert done.returncode == 1 and done.tail == "two words"
    assert (tmp_path / "log").read_text().splitlines()[0] == "one"
    assert procs.log_tail(tmp_path / "missing") == ""
    assert procs.one_line("x" * 400).endswith("...") and len(procs.one_line("x" * 400)) == 300


def test_the_child_knows_its_parent_and_gets_extra_environment(tmp_path):
    code = f"import os; print(os.environ[{procs.PARENT_ENV!r}], os.environ['MORTPLAN_TEST_X'])"
    done = procs.run(_py(code), log=tmp_path / "log", timeout=30, env={"MORTPLAN_TEST_X": "y"})
    assert done.tail == f"{os.getpid()} y"


def test_the_memory_cap_holds_for_the_child_and_what_it_starts(tmp_path):
    """Under a 200 MiB address-space cap a 400 MiB allocation fails, in the child and in a grandchild."""
    alloc = (
        "try:\n    b = bytearray(400 * 2**20)\nexcept MemoryError:\n    print('refused')\nelse:\n    print('granted')"
    )
    child = _py(
        f"""
        import subprocess, sys
        exec({alloc!r})
        sys.stdout.flush()
        subprocess.run([sys.executable, "-c", {alloc!r}])
        """
    )
    done = procs.run(child, log=tmp_path / "log", timeout=60, memory_mb=200)
    assert done.returncode == 0, (tmp_path / "log").read_text()
    assert (tmp_path / "log").read_text().split() == ["refused", "refused"]
    free = procs.run(_py(alloc), log=tmp_path / "log2", timeout=60)
    assert free.tail == "granted"  # the cap, not the machine, refused it
    with pytest.raises(ValueError, match="memory_mb"):
        procs.run(_py("pass"), log=tmp_path / "log3", memory_mb=0)


def test_ctrl_c_in_the_caller_kills_the_child(tmp_path):
    started: list[subprocess.Popen] = []

    def interrupt(proc):
        started.append(proc)
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        procs.run(_py("import time; time.sleep(120)"), log=tmp_path / "log", timeout=60, on_start=interrupt)
    assert wait_dead(started[0].pid)


@pytest.mark.skipif(not hasattr(os, "killpg"), reason="POSIX process groups")
@pytest.mark.parametrize("late", [False, True], ids=["running", "parent-gone-before-start"])
def test_a_child_dies_with_its_killed_parent(tmp_path, late):
    """Kill the parent with SIGKILL (no chance to clean up): the child runs its cleanup and takes its
    own process group, grandchild included, down. ``late``: the parent is already dead when the
    child arms the watch (it must notice at once)."""
    pids, scratch = tmp_path / "pids", tmp_path / "scratch"
    scratch.mkdir()
    child = f"""
        import os, shutil, subprocess, sys, time
        sys.path.insert(0, {ROOT!r})
        if {late}:
            time.sleep(1.0)  # the parent is killed meanwhile
        g = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(120)"])
        open({str(pids)!r}, "w").write(f"{{os.getpid()}} {{g.pid}}")
        from mortplan.procs import die_with_parent
        die_with_parent(cleanup=lambda: shutil.rmtree({str(scratch)!r}))
        time.sleep(120)
        """
    parent = f"""
        import sys
        sys.path.insert(0, {ROOT!r})
        from mortplan.procs import run
        run({_py(child)!r}, log={str(tmp_path / 'log')!r}, timeout=120)
        """
    proc = subprocess.Popen(_py(parent))
    if late:
        time.sleep(0.5)
        proc.send_signal(signal.SIGKILL)
        proc.wait()
    deadline = time.monotonic() + 20
    while not (pids.exists() and len(pids.read_text().split()) == 2) and time.monotonic() < deadline:
        time.sleep(0.05)
    child_pid, grandchild = map(int, pids.read_text().split())
    if not late:
        proc.send_signal(signal.SIGKILL)
        proc.wait()
    assert wait_dead(child_pid, grandchild), "the child outlived its killed parent"
    assert not scratch.exists(), "the child's cleanup did not run"


# unified-planning starts every PDDL engine with start_new_session=True: out of the process group.
_ESCAPER = """
        import os, subprocess, sys, time
        g = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(120)"], start_new_session=True)
        open({pidfile!r}, "w").write(f"{{os.getpid()}} {{g.pid}}")
        print("started", flush=True)
        {rest}
        """


def _escaped_pids(pidfile: Path) -> tuple[int, int]:
    deadline = time.monotonic() + 20
    while not (pidfile.exists() and len(pidfile.read_text().split()) == 2) and time.monotonic() < deadline:
        time.sleep(0.05)
    child, grandchild = map(int, pidfile.read_text().split())
    assert os.getsid(grandchild) != os.getsid(child), "the grandchild was meant to leave the session"
    return child, grandchild


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="the run token is read from /proc")
@pytest.mark.parametrize("rest", ["time.sleep(120)", "pass"], ids=["killed-at-the-limit", "child-exits"])
def test_a_grandchild_in_a_new_session_dies_with_the_run(tmp_path, rest):
    """The group kill misses a process in another session; the run's token finds it."""
    pidfile = tmp_path / "pids"
    child = _py(_ESCAPER.format(pidfile=str(pidfile), rest=rest))
    done = procs.run(child, log=tmp_path / "log", timeout=2.0)
    assert done.tail == "started"
    assert done.timed_out == (rest != "pass")
    child_pid, grandchild = map(int, pidfile.read_text().split())
    assert wait_dead(child_pid, grandchild), "a process in a new session outlived the run"


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="parent-death signal and /proc are Linux-only")
def test_a_grandchild_in_a_new_session_dies_with_a_killed_parent(tmp_path):
    pidfile = tmp_path / "pids"
    child = f"""
        import os, subprocess, sys, time
        sys.path.insert(0, {ROOT!r})
        from mortplan.procs import die_with_parent
        die_with_parent()
        g = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(120)"], start_new_session=True)
        open({str(pidfile)!r}, "w").write(f"{{os.getpid()}} {{g.pid}}")
        time.sleep(120)
        """
    parent = f"""
        import sys
        sys.path.insert(0, {ROOT!r})
        from mortplan.procs import run
        run({_py(child)!r}, log={str(tmp_path / 'log')!r}, timeout=120)
        """
    proc = subprocess.Popen(_py(parent))
    child_pid, grandchild = _escaped_pids(pidfile)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    assert wait_dead(child_pid, grandchild), "a process in a new session outlived the killed parent"


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="the run token is read from /proc")
def test_a_run_inside_a_run_carries_both_tokens(tmp_path):
    """The outer run's kill reaches what the inner run's child started (the compare worker runs engines)."""
    code = f"import os; print(os.environ[{procs.RUN_ENV!r}])"
    inner = f"""
        import sys
        sys.path.insert(0, {ROOT!r})
        from mortplan.procs import run
        print(run({_py(code)!r}, log={str(tmp_path / 'inner.log')!r}, timeout=30).tail)
        """
    done = procs.run(_py(inner), log=tmp_path / "log", timeout=60)
    tokens = done.tail.split(":")
    assert len(tokens) == 2 and all(tokens) and tokens[0] != tokens[1], done.tail
