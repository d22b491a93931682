"""A second core for one conversion: a forked child that streams pickled results back.

Converting one file is a chain of pure-Python steps, so one process uses one core. On a
machine with more, sceneconv forks a child for work whose result does not depend on
anything the parent does meanwhile (reading and pre-parsing the blocks ahead of the
event loop; formatting part of the output). The rules that keep this invisible:

* The child only ever *computes*: it never writes a file, prints or reports. What it
  sends is a value the parent would otherwise have computed itself, and the parent
  can always compute it itself instead: if the child fails, dies or sends something
  unreadable, the parent carries on alone. Output and report are the same either way.
* Only ``fork`` is used (the child inherits the loaded plugins and arrays, nothing is
  pickled on the way in), and only on Linux, from a single-threaded process: macOS's
  system libraries are not fork-safe, Windows has no fork, and forking beside other
  threads can deadlock the child. Otherwise everything runs in one process.
* The child never returns into the caller's stack: it leaves with ``os._exit``.
"""

from __future__ import annotations

import mmap
import os
import pickle
import signal
import struct
import sys
from collections.abc import Callable, Iterator, Sequence
from typing import Any, TypeVar

from sceneconv.core import tuning

_LEN = struct.Struct("<Q")

#: Set in a forked child: a child never forks again (no process trees).
_IN_CHILD = False
#: In a forked child, the parent's process id (see :func:`parent_alive`).
_PARENT = 0


def parent_alive() -> bool:
    """In a forked child: whether the parent still runs (an orphan is re-parented, so
    its parent id changes). What a child's waits check, so it never waits for nobody."""
    return os.getppid() == _PARENT


def available() -> bool:
    """Whether a conversion may use a forked helper process on this machine.

    Not from a process running other threads: a fork copies only the calling thread, and
    a lock another thread held at that moment would stay locked in the child forever.
    """
    if _IN_CHILD or not sys.platform.startswith("linux") or not hasattr(os, "fork"):
        return False
    import threading  # (here: a small file's conversion never asks, nor imports it)

    if threading.active_count() > 1:
        return False
    try:
        cpus = len(os.sched_getaffinity(0))
    except (AttributeError, OSError):  # pragma: no cover - Linux always has it
        cpus = os.cpu_count() or 1
    return cpus > 1


class ChildGone(Exception):
    """The child stopped without finishing its stream (crash, kill, error)."""


class Child:
    """A forked process running ``work(send)``; the parent reads what it sends, in order.

    ``send(obj)`` pickles one message to a pipe; a full pipe (1 MiB, :func:`_widen`)
    makes the child wait, so it never runs more than that far ahead of the parent.
    With ``ring`` (a :class:`~sceneconv.core.sharedtext.TextRing` made before this
    fork), ``send(obj, shared=True)`` sends the message's big strings through shared
    memory instead (a block of a huge mesh).
    """

    def __init__(self, work: Callable[..., None], ring: Any = None) -> None:
        read_fd, write_fd = os.pipe()
        _widen(write_fd)
        parent = os.getpid()
        pid = os.fork()
        if pid == 0:  # the child
            os.close(read_fd)
            _child_main(work, write_fd, ring, parent)
        os.close(write_fd)
        self.ring = ring
        self.pid = pid
        self._stream = os.fdopen(read_fd, "rb", buffering=1 << 20)
        self._done = False

    def messages(self) -> Iterator[Any]:
        """Each message, in order. Raises :class:`ChildGone` if the stream stops early."""
        read = self._stream.read
        while True:
            head = read(_LEN.size)
            if len(head) < _LEN.size:
                raise ChildGone("the helper process stopped early")
            (size,) = _LEN.unpack(head)
            if size == 0:  # the end marker
                self._done = True
                return
            shared = bool(size & _SHARED)
            size &= ~_SHARED
            data = read(size)
            if len(data) < size:
                raise ChildGone("the helper process stopped mid-message")
            try:
                obj = (self.ring.loads(data, self.alive) if shared and self.ring is not None
                       else pickle.loads(data))
            except Exception as exc:  # noqa: BLE001 - any unreadable message: carry on alone
                raise ChildGone(f"unreadable message from the helper: {exc}") from None
            yield obj

    def alive(self) -> bool:
        """Whether the child is still running (a zombie counts as gone)."""
        if not self.pid:
            return False
        try:
            pid, _ = os.waitpid(self.pid, os.WNOHANG)
        except ChildProcessError:
            return False
        if pid:
            self.pid = 0  # reaped here: close() must not wait for it again
            return False
        return True

    @property
    def finished(self) -> bool:
        """Whether the whole stream, end marker included, has been read."""
        return self._done

    def close(self) -> None:
        """Stop the child (if still running) and reap it. Safe to call more than once."""
        if self.pid:
            if not self._done:
                try:
                    os.kill(self.pid, signal.SIGKILL)
                except ProcessLookupError:  # pragma: no cover - already gone
                    pass
            try:
                os.waitpid(self.pid, 0)
            except ChildProcessError:  # pragma: no cover - already reaped
                pass
            self.pid = 0
        self._stream.close()

    def __enter__(self) -> Child:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def _widen(fd: int) -> None:
    """Let the pipe hold up to 1 MiB (Linux's default limit; 64 KiB otherwise), so the
    child can work several messages ahead instead of waiting for each read."""
    try:
        import fcntl

        fcntl.fcntl(fd, getattr(fcntl, "F_SETPIPE_SZ", 1031), 1 << 20)
    except (ImportError, OSError):  # pragma: no cover - a lower system limit: keep 64 KiB
        pass


#: The length prefix's top bit: the message's big strings are in the shared file.
_SHARED = 1 << 63


def _child_main(work: Callable[..., None], fd: int, ring: Any = None, parent: int = 0) -> None:
    global _IN_CHILD, _PARENT
    _IN_CHILD = True
    _PARENT = parent
    code = 1
    try:
        # The parent handles Ctrl-C and kills the child; the child must not print a
        # KeyboardInterrupt traceback of its own.
        signal.signal(signal.SIGINT, signal.SIG_IGN)
        out = os.fdopen(fd, "wb", buffering=1 << 20)

        def send(obj: Any, shared: bool = False) -> None:
            if shared and ring is not None:
                data = ring.dumps(obj, parent_alive)
                if data is None:
                    raise ChildGone("the parent is gone")
                out.write(_LEN.pack(len(data) | _SHARED))
            else:
                data = pickle.dumps(obj, protocol=pickle.HIGHEST_PROTOCOL)
                out.write(_LEN.pack(len(data)))
            out.write(data)
            out.flush()  # the parent may be waiting for exactly this message

        work(send)
        out.write(_LEN.pack(0))
        out.flush()
        code = 0
    except BaseException:  # noqa: BLE001 - the parent notices the missing end marker
        pass
    finally:
        os._exit(code)


T = TypeVar("T")
R = TypeVar("R")

_ENDS = struct.Struct("<qq")  # [first unclaimed item, one past the last unclaimed item]



def map_shared(fn: Callable[[T], R], items: Sequence[T], enabled: bool = True,
               finish: Callable[[R], R] | None = None) -> list[R]:
    """``[fn(x) for x in items]``, with a forked child computing part of it.

    For pure, deterministic ``fn`` only (it must not report, write or depend on order).
    The parent takes items from the front and the child from the back, each claiming
    one item at a time in shared memory, until they meet: the split follows the real
    cost of each item on each core (no estimate to tune), and both finish together.
    ``finish`` must not change what a result means; when the work is shared it is
    applied to every result (e.g. to format lazily held text now, on both sides, rather
    than in the parent alone later). Whatever the child does not deliver, the parent
    computes itself, so the result is the same either way.
    """
    n = len(items)
    if not enabled or n < 2 or not available():
        return [fn(x) for x in items]
    done = finish or (lambda r: r)
    ends = mmap.mmap(-1, _ENDS.size)
    _ENDS.pack_into(ends, 0, 0, n)
    import multiprocessing  # (about 10 ms: only when a helper process is forked)

    lock = multiprocessing.get_context("fork").Lock()

    def work(send: Callable[[Any], None]) -> None:
        # One message at the end: the parent reads only after its own share, and the
        # results outgrow the pipe, so sending as it goes would stall the child meanwhile.
        mine: list[R] = []
        while True:
            with Claim(lock, parent_alive) as claim:
                lo, hi = _ENDS.unpack_from(ends, 0)
                if hi <= lo or not claim.held:
                    break
                _ENDS.pack_into(ends, 0, lo, hi - 1)
            mine.append(done(fn(items[hi - 1])))
        send(mine)  # items n-1, n-2, ... in that order

    with Child(work) as child:
        out: list[R] = []
        while True:
            with Claim(lock, child.alive) as claim:
                lo, hi = _ENDS.unpack_from(ends, 0)
                if hi <= lo or not claim.held:
                    break  # (not held: the child died; the rest is computed below)
                _ENDS.pack_into(ends, 0, lo + 1, hi)
            out.append(done(fn(items[lo])))
        got: list[R] = []
        try:
            for batch in child.messages():
                got += batch
        except ChildGone:
            pass
    theirs = got[: n - len(out)]
    # What the child claimed and did not deliver (it stopped early) is computed here.
    out += [done(fn(x)) for x in items[len(out) : n - len(theirs)]]
    out += reversed(theirs)
    return out


class Claim:
    """``with Claim(lock, other_alive) as claim:`` the lock parent and child share, unless
    the other process died (possibly holding it, which would block this one forever):
    then ``claim.held`` is False and the caller goes on alone."""

    def __init__(self, lock: Any, other_alive: Callable[[], bool]) -> None:
        self.lock = lock
        self.other_alive = other_alive
        self.held = False

    def __enter__(self) -> Claim:
        while not self.lock.acquire(timeout=tuning.LOCK_PATIENCE_SECONDS):
            if not self.other_alive():
                return self
        self.held = True
        return self

    def __exit__(self, *exc: object) -> None:
        if self.held:
            self.lock.release()
