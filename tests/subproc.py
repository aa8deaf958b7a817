"""Subprocesses for the interrupt tests: their output read line by line as it comes (progress
bars included), Ctrl-C sent once a state is reached, and the time from the signal to the exit
(CPU and wall)."""

from __future__ import annotations

import fcntl
import os
import pty
import re
import signal
import struct
import subprocess
import sys
import termios
import textwrap
import threading
import time

import pytest

STOP_S = 1.0
"""Most CPU time (s) a process may use from SIGINT to its exit (the work polls Ctrl-C every
0.02-0.1 s of wall time; the rest is writing what was computed, 0.1-0.5 s)."""
WALL_S = 10.0
"""Most wall time (s) from SIGINT to the exit (about STOP_S on an idle machine; more under load,
e.g. pytest -n 4 on 2 cores)."""
START_TIMEOUT_S = 300.0
"""Longest wait for the work to report progress (imports and model set-up, under load)."""


def cpu_seconds(pid: int) -> float:
    """CPU time (user + system, all threads) of a running process, s."""
    with open(f"/proc/{pid}/stat") as f:
        fields = f.read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


class Child:
    """A subprocess whose output (stdout and stderr together) is read by a thread, split into
    lines at newlines and carriage returns (progress bars redraw with ``\\r``)."""

    def __init__(self, args: list[str], tty: bool = False, env: dict | None = None):
        env = {
            **os.environ,
            "MPLBACKEND": "Agg",
            "RAYON_NUM_THREADS": "2",
            "COLUMNS": "120",
            "PYTHONUNBUFFERED": "1",
            **(env or {}),
        }
        self.lines: list[str] = []
        self.tail = ""  # the line being written
        self._cond = threading.Condition()
        self._done = False
        if tty:
            # a terminal for stdout and stderr: progress bars that only show on one do
            master, slave = pty.openpty()
            # 40 x 120 characters (a terminal of size 0 gets bars of width 0)
            fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", 40, 120, 0, 0))
            self.proc = subprocess.Popen(args, stdout=slave, stderr=slave, env=env)
            os.close(slave)
            self._read = lambda: _read_pty(master)
            self._close = lambda: os.close(master)
        else:
            self.proc = subprocess.Popen(
                args, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, env=env
            )
            self._read = lambda: self.proc.stdout.read1(4096)
            self._close = self.proc.stdout.close
        self._thread = threading.Thread(target=self._reader, daemon=True)
        self._thread.start()

    def _reader(self):
        buf = ""
        while True:
            chunk = self._read()
            if not chunk:
                break
            buf += chunk.decode(errors="replace")
            *full, buf = re.split(r"[\r\n]", buf)
            with self._cond:
                self.lines.extend(ln for ln in full if ln.strip())
                # a bar redrawn with "\r" ends its line at the next redraw: match it now
                self.tail = buf
                self._cond.notify_all()
        with self._cond:
            if buf.strip():
                self.lines.append(buf)
            self.tail = ""
            self._done = True
            self._cond.notify_all()
        self._close()

    @property
    def output(self) -> str:
        with self._cond:
            return "\n".join(self.lines)

    def wait_for(
        self, pattern: str, accept=lambda m: True, timeout: float = START_TIMEOUT_S, tail=False
    ):
        """The first line matching ``pattern`` (and ``accept(match)``), also the line being
        written with ``tail`` (a progress bar); fails if the process ends or nothing matches
        within ``timeout`` s."""
        rx = re.compile(pattern)
        deadline = time.monotonic() + timeout
        seen = 0
        with self._cond:
            while True:
                for ln in [*self.lines[seen:], self.tail if tail else ""]:
                    m = rx.search(ln)
                    if m and accept(m):
                        return m
                seen = len(self.lines)
                if self._done:
                    pytest.fail(f"ended before {pattern!r}:\n{self.output_unlocked()}")
                left = deadline - time.monotonic()
                if left <= 0:
                    self.proc.kill()
                    pytest.fail(f"no {pattern!r} in {timeout} s:\n{self.output_unlocked()}")
                self._cond.wait(left)

    def wait_cpu(self, seconds: float, timeout: float = START_TIMEOUT_S):
        """Wait until the process has computed ``seconds`` more of CPU time (all threads): work
        that reports no progress of its own is then well inside its loop."""
        start = cpu_seconds(self.proc.pid)
        deadline = time.monotonic() + timeout
        while cpu_seconds(self.proc.pid) - start < seconds:
            if self.proc.poll() is not None:
                pytest.fail(f"ended while computing:\n{self.output}")
            if time.monotonic() > deadline:
                self.proc.kill()
                pytest.fail(f"not {seconds} s of CPU in {timeout} s:\n{self.output}")
            time.sleep(0.01)  # polling /proc, not a wait for the work

    def output_unlocked(self) -> str:
        return "\n".join(self.lines)

    def interrupt(self) -> tuple[int, Stop]:
        """Send SIGINT; the exit code and the time from the signal to the exit."""
        cpu0 = cpu_seconds(self.proc.pid)
        t0 = time.monotonic()
        self.proc.send_signal(signal.SIGINT)
        # a process still there after 120 s is killed (and fails on its wall time)
        guard = threading.Timer(120.0, self.proc.kill)
        guard.start()
        try:
            _, status, usage = os.wait4(self.proc.pid, 0)
        finally:
            guard.cancel()
        wall = time.monotonic() - t0
        self.proc.returncode = os.waitstatus_to_exitcode(status)
        self._thread.join(10)
        return self.proc.returncode, Stop(usage.ru_utime + usage.ru_stime - cpu0, wall)


def _read_pty(fd: int) -> bytes:
    try:
        return os.read(fd, 4096)
    except OSError:  # EIO: the other side is closed
        return b""


def python(*parts: str) -> Child:
    """``python -c`` of the parts, each dedented."""
    return Child([sys.executable, "-c", "\n".join(textwrap.dedent(p) for p in parts)])


class Stop:
    """CPU and wall time (s) from SIGINT to the exit."""

    def __init__(self, cpu: float, wall: float):
        self.cpu, self.wall = cpu, wall

    def __repr__(self):
        return f"{self.cpu:.2f} s of CPU, {self.wall:.2f} s of wall time"


def stops_in_time(child: Child, stop: Stop):
    print(f"from SIGINT to the exit: {stop}")  # shown with pytest -rA
    assert stop.cpu <= STOP_S and stop.wall <= WALL_S, f"{stop}:\n{child.output}"


def result_line(child: Child, name: str) -> str:
    m = re.search(rf"^{name} (.*)$", child.output, re.M)
    assert m, child.output
    return m.group(1)


def mrrotor(*args: str) -> Child:
    """The command line on a terminal, as a user presses Ctrl-C: every progress bar shows."""
    return Child([sys.executable, "-m", "mrrotor", *args], tty=True)
