"""Big strings from a forked helper to its parent through shared memory, not the pipe.

The read-ahead helper (:mod:`sceneconv.core.readahead`) sends every block it cuts through
a pipe, pickled. For one huge block (a 70 MB mesh, a mesh animation whose frames are all
one block) that costs a pickle of the list texts in the helper, the trip through the pipe
(1 MiB at a time) and an unpickle in the parent: about 0.25 s for 70 MB on the benchmark
machine, while the parent has nothing else to do but wait. With a :class:`TextRing`, a
message marked ``shared`` carries each string of at least
``tuning.SHARED_TEXT_MIN_CHARS`` characters as a reference to an anonymous shared file (a
``memfd``, made before the fork, so a killed process leaves nothing behind): written there
once by the helper, read once by the parent (about half the time: 0.15 s of the 0.28 s).

Memory stays bounded: the helper writes the strings one after the other and, once the
parent has read everything written, empties the file; when the strings not yet read
would exceed ``tuning.SHARED_TEXT_MAX_BYTES``, it waits for the parent first (a single
bigger string goes through an empty file).
"""

from __future__ import annotations

import io
import mmap
import os
import pickle
import struct
import time
from collections.abc import Callable
from typing import Any

from sceneconv.core import forking, tuning

_COUNTS = struct.Struct("<qq")  # [bytes written by the helper, bytes read by the parent]


class TextRing:
    """The shared file and its two counters; one per helper, made before the fork."""

    def __init__(self, lock: Any) -> None:
        self.fd = os.memfd_create("sceneconv-text", getattr(os, "MFD_CLOEXEC", 0))
        self.counts = mmap.mmap(-1, _COUNTS.size)  # (anonymous: shared with the child)
        self.lock = lock
        self.end = 0  # the helper's next write offset
        self.written = 0  # the helper's own count (it alone writes that counter)

    @classmethod
    def create(cls, lock: Any) -> TextRing | None:
        """A ring, or None where none can be made (no memfd on this system, or refused):
        the pipe then carries everything, as it always can."""
        if not hasattr(os, "memfd_create"):
            return None
        try:
            return cls(lock)
        except OSError:
            return None

    def close(self) -> None:
        try:
            os.close(self.fd)
        except OSError:  # pragma: no cover - closed already
            pass
        self.counts.close()

    # -- the helper's side ---------------------------------------------------------------
    def dumps(self, obj: Any, other_alive: Callable[[], bool]) -> bytes | None:
        """``obj`` pickled, its big strings written to the shared file; None if the parent
        died while the helper waited for room."""
        out = io.BytesIO()
        pickler = pickle.Pickler(out, protocol=pickle.HIGHEST_PROTOCOL)
        gone = False
        before = self.written  # by earlier messages

        def persistent_id(value: Any) -> tuple[int, int, bool] | None:
            nonlocal gone
            if type(value) is not str or len(value) < tuning.SHARED_TEXT_MIN_CHARS:
                return None
            ascii_ = value.isascii()  # (the usual case: the cheapest encoding both ways)
            data = value.encode("ascii") if ascii_ else value.encode("utf-8", "surrogatepass")
            if not self._make_room(len(data), before, other_alive):
                gone = True
                return None
            os.pwrite(self.fd, data, self.end)
            at = self.end
            self.end += len(data)
            self.written += len(data)
            with forking.Claim(self.lock, other_alive) as claim:
                if not claim.held:
                    gone = True
                    return None
                _, read = _COUNTS.unpack_from(self.counts, 0)
                _COUNTS.pack_into(self.counts, 0, self.written, read)
            return (at, len(data), ascii_)

        pickler.persistent_id = persistent_id  # type: ignore[method-assign]
        pickler.dump(obj)
        return None if gone else out.getvalue()

    def _make_room(self, size: int, before: int, other_alive: Callable[[], bool]) -> bool:
        """Empty the file once the parent has read all of it; when what it has not read
        yet and ``size`` more would exceed the bound, wait until it has read the earlier
        messages' texts (``before`` bytes in all): this message's own cannot be read
        before it is sent, so they are never waited for."""
        while True:
            with forking.Claim(self.lock, other_alive) as claim:
                if not claim.held:
                    return False
                _, read = _COUNTS.unpack_from(self.counts, 0)
            if read == self.written:
                if self.end:
                    os.ftruncate(self.fd, 0)  # (frees the pages)
                    self.end = 0
                return True
            if self.end + size <= tuning.SHARED_TEXT_MAX_BYTES or read >= before:
                return True
            if not other_alive():
                return False
            time.sleep(0.001)

    # -- the parent's side ---------------------------------------------------------------
    def loads(self, data: bytes, other_alive: Callable[[], bool]) -> Any:
        """A message pickled by :meth:`dumps`, its strings read from the shared file.
        Raises ``pickle.UnpicklingError`` if one cannot be read (the helper died)."""
        unpickler = pickle.Unpickler(io.BytesIO(data))

        def persistent_load(ref: tuple[int, int, bool]) -> str:
            at, size, ascii_ = ref
            raw = os.pread(self.fd, size, at)
            if len(raw) != size:
                raise pickle.UnpicklingError("a shared string is cut short")
            with forking.Claim(self.lock, other_alive) as claim:
                if not claim.held:
                    raise pickle.UnpicklingError("the helper died holding the lock")
                written, read = _COUNTS.unpack_from(self.counts, 0)
                _COUNTS.pack_into(self.counts, 0, written, read + size)
            return raw.decode("ascii") if ascii_ else raw.decode("utf-8", "surrogatepass")

        unpickler.persistent_load = persistent_load  # type: ignore[method-assign]
        return unpickler.load()
