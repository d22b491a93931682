"""Every speed threshold of sceneconv, in one place.

None of these changes what a conversion writes or reports: they only choose between
ways of computing the same result (one process or two, a fast parse or the general
one, how big a piece of text is handled at once). Each was measured on the benchmark
files (``benchmarks/``, ``docs/benchmarks.md``); change one only with the figures.
"""

from __future__ import annotations

# -- reading --------------------------------------------------------------------------
#: Characters the reader pulls from the decoded stream at a time (4 Mi).
READ_CHUNK_CHARS = 1 << 22

# -- the read-ahead process (core/readahead.py) ----------------------------------------
#: Below this file size the fork and the pickling cost more than they save.
READ_AHEAD_MIN_BYTES = 1 << 21
#: Blocks the parent must have in hand before the child spends time parsing ahead.
READ_AHEAD_MIN_LEAD = 8
#: A block with this much list text is shared out when the parent waits for it.
READ_AHEAD_SPLIT_CHARS = 1 << 20
#: A block holding a list text this long goes to the parent through shared memory
#: (core/sharedtext.py), its texts of this length or more: pickling them through the
#: pipe cost about 0.25 s per 70 MB while the parent waited.
SHARED_TEXT_MIN_CHARS = 1 << 16
#: The helper waits for the parent before the texts not read yet pass this many bytes.
SHARED_TEXT_MAX_BYTES = 1 << 27

# -- bulk lists (core/numeric.py, core/facelist.py) -------------------------------------
#: Lists shorter than this take the float parse (the integer path's checks cost more).
FIXED_POINT_MIN_CHARS = 6144
#: Lists are parsed in pieces of whole lines of about this many characters (bounds the
#: working memory of the fixed-point and face-list parses).
LIST_PIECE_CHARS = 1 << 20

# -- writing (core/writer.py) -------------------------------------------------------------
#: Formatting fewer numbers than this in all is not worth a helper process.
SHARED_FORMAT_MIN_VALUES = 400_000
#: Tables of at most this many numbers are formatted together, stacked by kind and width.
BATCH_FORMAT_MAX_VALUES = 4096
#: Numbers per piece when the formatting of big arrays is shared between two processes.
SHARED_FORMAT_PIECE_VALUES = 150_000
#: ``MaWriter.fill_each``: below this much work in all (in the caller's unit; the
#: geometry plugin counts faces) the blocks are filled in this process.
SHARED_FILL_MIN_WORK = 20_000
#: ``MaWriter.fill_each`` on two cores: blocks are filled and formatted in chunks of up to
#: this many (a chunk's small tables formatted together, not one call per table).
FILL_CHUNK_BLOCKS = 16

#: The geometry plugin writes meshes in batches of about this many faces, each spilled out
#: of memory before the next is built, when a scene has more than one batch.
SPILL_BATCH_FACES = 100_000
#: The writer formats and writes the output about this many numbers at a time (bounds
#: the text held at once; the two-core formatting works within each such chunk).
WRITE_CHUNK_VALUES = 4_000_000
#: A process that writes many files into one folder looks for killed runs' temporary
#: files there at its first write and then at most this often (the look reads the
#: whole folder: at every write, a batch into one folder would cost N² entries).
STALE_SCAN_SECONDS = 60.0

# -- helper processes (core/forking.py) --------------------------------------------------
#: How long a claim waits for the shared lock before checking that the other process lives.
LOCK_PATIENCE_SECONDS = 1.0
