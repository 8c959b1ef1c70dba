"""Serial links: `DEVICE[,BAUD]` (`/dev/ttyACM0,921600`) opens a tty raw at that baud rate and
reopens it when it goes away (a USB adapter replugged); `pty[:PATH]` makes a pseudo-terminal
pair and serves its master end, the slave end being the device a client opens (PATH, if given,
is a symlink to it)."""

from __future__ import annotations

import contextlib
import errno
import os
import sys
from pathlib import Path

from smc_offboard.mavlink.stream import READ_CHUNK, StreamLink
from smc_offboard.mavlink.transport import LinkError, LinkSetup


def _termios():
    if sys.platform == "win32":
        raise LinkError("serial links need a POSIX system (termios)")
    import termios
    import tty

    return termios, tty


def _make_raw(fd: int, baud: int | None, url: str) -> None:
    """8N1, raw (no echo, no line editing, no CR/LF translation, no XON/XOFF or RTS/CTS flow
    control), at `baud` if given: what a MAVLink serial link needs."""
    termios, tty = _termios()
    tty.setraw(fd)
    attrs = termios.tcgetattr(fd)
    attrs[2] |= termios.CLOCAL | termios.CREAD
    attrs[2] &= ~getattr(termios, "CRTSCTS", 0)
    if baud is not None:
        speed = getattr(termios, f"B{baud}", None)
        if speed is None:
            raise LinkError(f"{url!r}: baud rate {baud} is not one this system's termios knows")
        attrs[4] = attrs[5] = speed
    termios.tcsetattr(fd, termios.TCSANOW, attrs)


class SerialLink(StreamLink):
    """`DEVICE[,BAUD]`: a serial device (a flight controller's USB or UART port, or the slave
    end of a pseudo-terminal), raw at BAUD (default 115200; a pty ignores it). Reopened when it
    goes away."""

    def __init__(self, url: str, kind: str, device: str, baud: int, setup: LinkSetup) -> None:
        _termios()
        super().__init__(url, setup)
        self.device, self.baud = device, baud
        self.fd: int | None = None
        try:
            self._open()
        except OSError as exc:
            self.close()
            raise LinkError(f"{url!r}: cannot open {device}: {exc.strerror}") from None
        except LinkError:
            self.close()
            raise
        self._up()

    def _open(self) -> None:
        termios, _ = _termios()
        fd = os.open(self.device, os.O_RDWR | os.O_NOCTTY | os.O_NONBLOCK)
        try:
            if not os.isatty(fd):
                raise LinkError(f"{self.url!r}: {self.device} is not a terminal device")
            _make_raw(fd, self.baud, self.url)
            # Whatever waited in the input queue is from before us: a stale burst.
            termios.tcflush(fd, termios.TCIFLUSH)
        except BaseException:
            os.close(fd)
            raise
        self.fd = fd

    def _stream_fd(self) -> int:
        return self.fd

    def _read(self) -> bytes:
        return os.read(self.fd, READ_CHUNK)

    def _write(self, data: memoryview) -> int:
        return os.write(self.fd, data)

    def _shut(self) -> None:
        if self.fd is not None:
            os.close(self.fd)
            self.fd = None


class PtyLink(StreamLink):
    """`pty[:PATH]`: a pseudo-terminal pair whose master end this link serves; a client opens
    the slave end (`device`, or the symlink PATH) as it would a flight controller's serial
    port. The slave end is held open here too, so the link lives on while clients come and
    go."""

    # Nobody may be reading the slave end: a UART with no listener loses what it sends, and
    # a client that opens the device later must not get seconds of stale frames.
    max_pending = 4096

    def __init__(self, url: str, kind: str, path: str, _: int, setup: LinkSetup) -> None:
        _termios()
        self.master, self._slave = os.openpty()
        try:
            # Raw on the slave side: no echo of what we write back to us, no line discipline.
            _make_raw(self._slave, None, url)
            os.set_blocking(self.master, False)
            self.device = os.ttyname(self._slave)
            self.link_path: Path | None = None
            if path:
                self.link_path = Path(path)
                if self.link_path.is_symlink():
                    self.link_path.unlink()
                self.link_path.symlink_to(self.device)
        except OSError as exc:
            os.close(self.master)
            os.close(self._slave)
            raise LinkError(f"{url!r}: cannot make the pseudo-terminal: {exc.strerror}") from None
        super().__init__(url, setup)
        self._up()

    @property
    def client_url(self) -> str:
        """The device a client opens (PATH when given)."""
        return str(self.link_path or self.device)

    def _open(self) -> None:
        raise OSError(errno.EIO, "the pseudo-terminal is gone")

    def _stream_fd(self) -> int:
        return self.master

    def _read(self) -> bytes:
        try:
            return os.read(self.master, READ_CHUNK)
        except OSError as exc:
            if exc.errno == errno.EIO:
                # (No slave open: with ours held, not expected; nothing to read.)
                raise BlockingIOError from None
            raise

    def _write(self, data: memoryview) -> int:
        return os.write(self.master, data)

    def _shut(self) -> None:
        pass

    def close(self) -> None:
        """Close both ends and remove the symlink."""
        super().close()
        for fd in (self.master, self._slave):
            with contextlib.suppress(OSError):
                os.close(fd)
        if self.link_path is not None:
            with contextlib.suppress(OSError):
                if self.link_path.is_symlink():
                    self.link_path.unlink()
