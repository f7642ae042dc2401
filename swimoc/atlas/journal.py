"""Append-only journal of finished chunks, next to the atlas output.

Layout for an output ``DIR/NAME.nc``::

    DIR/NAME.journal/definition.json   canonical definition + its hash (written once)
    DIR/NAME.journal/lock              flock'ed by the running sweep (one run at a time)
    DIR/NAME.journal/chunks/c000042.json   one finished chunk (values, statuses, messages)
    DIR/NAME.log                       run headers, per-chunk summaries, per-point solver output

Only the coordinating process writes the journal.  Each chunk file is written
to a temporary name, flushed, ``fsync``'ed and atomically renamed (then the
directory is ``fsync``'ed), so a sweep killed at any moment (Ctrl-C, SIGKILL,
power loss) leaves only complete chunk files; stray temporaries are removed
on the next start.  A chunk file is never overwritten: a finished chunk is
never recomputed.  Chunk files are JSON (``NaN`` stored as ``null``), never
pickle.
"""

from __future__ import annotations

import errno
import fcntl
import json
import os
import shutil
import uuid
from contextlib import contextmanager
from pathlib import Path
from typing import Any, Iterator, Mapping

from swimoc.atlas.definition import FORMAT, SweepDefinition

__all__ = ["Journal", "DefinitionMismatch", "SweepLocked", "journal_path", "log_path", "atomic_write_text"]


class DefinitionMismatch(ValueError):
    """The output (journal or netCDF) holds results of a different sweep definition."""


class SweepLocked(RuntimeError):
    """Another process is running this sweep."""


def journal_path(out: str | Path) -> Path:
    """Journal directory of the output ``out`` (``NAME.nc`` -> ``NAME.journal``)."""
    out = Path(out)
    return out.with_name(out.stem + ".journal") if out.suffix else out.with_name(out.name + ".journal")


def log_path(out: str | Path) -> Path:
    """Log file of the output ``out`` (``NAME.nc`` -> ``NAME.log``)."""
    out = Path(out)
    return out.with_name(out.stem + ".log") if out.suffix else out.with_name(out.name + ".log")


def _fsync_dir(path: Path) -> None:
    try:
        fd = os.open(path, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def atomic_write_text(path: Path, text: str, *, exclusive: bool = False) -> bool:
    """Write ``text`` to ``path`` atomically (temporary file, fsync, rename, fsync directory).

    Parameters
    ----------
    path : Path
    text : str
    exclusive : bool
        If True and ``path`` exists, leave it alone and return False.

    Returns
    -------
    bool
        True if the file was written.
    """
    path = Path(path)
    if exclusive and path.exists():
        return False
    tmp = path.with_name(f".{path.name}.{os.getpid()}.{uuid.uuid4().hex[:8]}.tmp")
    with open(tmp, "w") as f:
        f.write(text)
        f.flush()
        os.fsync(f.fileno())
    if exclusive:
        try:
            os.link(tmp, path)  # fails if path exists: never overwrite a finished chunk
        except FileExistsError:
            os.unlink(tmp)
            return False
        except OSError as e:  # filesystems without hard links
            if e.errno not in (errno.EPERM, errno.EOPNOTSUPP, errno.EXDEV, errno.EMLINK):
                raise
            if path.exists():
                os.unlink(tmp)
                return False
            os.replace(tmp, path)
        else:
            os.unlink(tmp)
    else:
        os.replace(tmp, path)
    _fsync_dir(path.parent)
    return True


class Journal:
    """The journal of one atlas output (see the module docstring).

    Parameters
    ----------
    out : str or Path
        The atlas output path (``.nc``); the journal lives next to it.
    """

    def __init__(self, out: str | Path) -> None:
        self.out = Path(out)
        self.dir = journal_path(self.out)
        self.chunk_dir = self.dir / "chunks"
        self.definition_file = self.dir / "definition.json"

    # ------------------------------------------------------------------ state
    def exists(self) -> bool:
        """True if the journal holds a definition."""
        return self.definition_file.exists()

    def stored_definition(self) -> dict[str, Any]:
        """The ``definition.json`` content (``hash``, ``definition``)."""
        return json.loads(self.definition_file.read_text())

    def open(self, defn: SweepDefinition) -> None:
        """Create the journal for ``defn``, or check that the existing one is for the same definition.

        Raises
        ------
        DefinitionMismatch
            If the journal holds a different definition (hash differs).
        """
        self.chunk_dir.mkdir(parents=True, exist_ok=True)
        if self.definition_file.exists():
            stored = self.stored_definition()
            if stored.get("hash") != defn.hash:
                raise DefinitionMismatch(
                    f"{self.dir} holds partial results of a different sweep definition (hash "
                    f"{str(stored.get('hash'))[:12]}..., this definition {defn.hash[:12]}...); refusing to mix them. "
                    f"Use another --out, or delete {self.dir} (and {self.out}) to start afresh.")
        else:
            doc = {"format": FORMAT, "hash": defn.hash, "definition": defn.to_dict(), "source": defn.source}
            atomic_write_text(self.definition_file, json.dumps(doc, indent=1, allow_nan=False) + "\n")
        for stray in self.chunk_dir.glob(".*.tmp"):
            try:
                stray.unlink()
            except OSError:
                pass

    @contextmanager
    def locked(self) -> Iterator[None]:
        """Hold an exclusive ``flock`` on the journal for the duration of a run.

        Raises
        ------
        SweepLocked
            If another process holds it.  (The OS releases the lock when the
            holder dies, even by SIGKILL.)
        """
        self.dir.mkdir(parents=True, exist_ok=True)
        fd = os.open(self.dir / "lock", os.O_RDWR | os.O_CREAT, 0o644)
        try:
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                raise SweepLocked(f"another process is running the sweep of {self.out} (lock {self.dir / 'lock'})") \
                    from None
            os.ftruncate(fd, 0)
            os.write(fd, f"{os.getpid()}\n".encode())
            yield
        finally:
            os.close(fd)

    def chunk_file(self, chunk: int) -> Path:
        """Path of the file of chunk ``chunk``."""
        return self.chunk_dir / f"c{int(chunk):06d}.json"

    def done_chunks(self) -> set[int]:
        """Ids of the journaled (finished) chunks."""
        if not self.chunk_dir.exists():
            return set()
        out = set()
        for f in self.chunk_dir.glob("c*.json"):
            try:
                out.add(int(f.stem[1:]))
            except ValueError:
                continue
        return out

    @staticmethod
    def encode(record: Mapping[str, Any], defn_hash: str, run_id: str) -> str:
        """The text of the chunk file of ``record`` (JSON; done in the worker that computed it, see the runner)."""
        doc = dict(record)
        doc.update({"format": FORMAT, "hash": defn_hash, "run_id": run_id})
        doc.pop("log", None)
        doc.pop("journal_text", None)
        return json.dumps(doc, separators=(",", ":"), allow_nan=False)

    def write(self, record: Mapping[str, Any], defn_hash: str, run_id: str) -> bool:
        """Journal one finished chunk atomically; returns False if it was already journaled.

        A ``journal_text`` entry of the record (:meth:`encode` of it, made by the
        worker) is written as it is.
        """
        text = record.get("journal_text") or self.encode(record, defn_hash, run_id)
        return atomic_write_text(self.chunk_file(record["chunk"]), text, exclusive=True)

    def records(self, defn_hash: str, chunks=None) -> Iterator[dict[str, Any]]:
        """All journaled chunk records (or those of ``chunks``), checked against ``defn_hash``, in chunk order."""
        for chunk in sorted(self.done_chunks() if chunks is None else chunks):
            rec = json.loads(self.chunk_file(chunk).read_text())
            if rec.get("hash") != defn_hash:
                raise DefinitionMismatch(f"{self.chunk_file(chunk)} belongs to another sweep definition")
            yield rec

    def remove(self) -> None:
        """Delete the journal directory."""
        shutil.rmtree(self.dir, ignore_errors=True)
