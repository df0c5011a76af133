"""Running a command on a pseudo-terminal, as a user at a terminal would: stdin, stdout and
stderr are the terminal (100 columns), it is the controlling terminal of the command's
session, so typing Ctrl-C (``b"\\x03"``) sends SIGINT to the whole foreground group."""

from __future__ import annotations

import fcntl
import os
import re
import select
import struct
import subprocess
import termios
import time
from collections.abc import Mapping, Sequence

COLUMNS = 100


class Terminal:
    """One command on a fresh pseudo-terminal; :attr:`raw` is all it printed so far."""

    def __init__(self, argv: Sequence[str], cwd: str | os.PathLike[str],
                 env: Mapping[str, str] | None = None):
        master, slave = os.openpty()
        fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", 40, COLUMNS, 0, 0))

        def controlling_terminal() -> None:
            os.setsid()
            fcntl.ioctl(0, termios.TIOCSCTTY, 0)

        self.proc = subprocess.Popen(list(argv), stdin=slave, stdout=slave, stderr=slave,
                                     cwd=cwd, env=None if env is None else dict(env),
                                     preexec_fn=controlling_terminal)
        os.close(slave)
        self.master = master
        self.raw = b""

    def _pump(self, wait: float) -> bool:
        """Read what is there within ``wait`` s; False once the terminal is closed."""
        ready, _, _ = select.select([self.master], [], [], wait)
        if not ready:
            return True
        try:
            data = os.read(self.master, 65536)
        except OSError:  # EIO: every writer has closed the terminal
            return False
        self.raw += data
        return bool(data)

    def wait_for(self, pattern: str, timeout: float = 120) -> None:
        """Read until ``pattern`` (a regex) appears in the output."""
        deadline = time.monotonic() + timeout
        while not re.search(pattern, self.text()):
            assert time.monotonic() < deadline, f"no {pattern!r} in:\n{self.text()[-3000:]}"
            if not self._pump(0.1) and self.proc.poll() is not None:
                raise AssertionError(f"ended without {pattern!r}:\n{self.text()[-3000:]}")

    def type(self, data: bytes) -> None:
        os.write(self.master, data)

    def finish(self, timeout: float = 300) -> int:
        """Read to the end; the exit status."""
        deadline = time.monotonic() + timeout
        while self._pump(0.2):
            if self.proc.poll() is not None and not select.select([self.master], [], [], 0)[0]:
                break
            assert time.monotonic() < deadline, f"still running:\n{self.text()[-3000:]}"
        os.close(self.master)
        return self.proc.wait(timeout=max(1.0, deadline - time.monotonic()))

    def text(self) -> str:
        """The output as the terminal shows it: a line is what its last carriage return left."""
        out = self.raw.decode("utf-8", "replace").replace("\r\n", "\n")
        return "\n".join(line.split("\r")[-1] for line in out.split("\n"))


def run_on_terminal(argv: Sequence[str], cwd: str | os.PathLike[str],
                    env: Mapping[str, str] | None = None, timeout: float = 300
                    ) -> tuple[int, str]:
    term = Terminal(argv, cwd, env)
    code = term.finish(timeout)
    return code, term.text()
