"""Stage results stored in the run folder, keyed by a hash of the settings they depend on.

Every stage result is a frozen dataclass of arrays. :class:`StageStore` keeps each one as
``<run>/cache/<stage>-<key>.pkl`` where ``key`` is :func:`settings_key` of exactly the settings
(and upstream keys) the stage depends on: a result whose settings changed has a different file
name and is simply not found, so a rerun recomputes exactly the stages whose inputs changed.
Files are written atomically (:func:`telewing.io.files.write_atomic`: a temporary file
in the same folder, then :func:`os.replace`), so
an interrupted run leaves either the complete previous file or none; a file that cannot be read
back counts as missing. A stage that saves its progress while it runs (the identification's
swarm, after every iteration) keeps it beside its result as ``<stage>-<key>.partial``
(:meth:`StageStore.save_checkpoint`), under the same key, and drops it once the result is
stored.

The files are Python pickles, a private cache of one run folder, not an exchange format (the
exchange formats are summary.json, the CSV table, VTU and PNG). :func:`dumps` pickles
``types.MappingProxyType`` (used by the settings and meshes for read-only mappings) as a plain
mapping rebuilt into a proxy on load, without registering anything globally.
"""

from __future__ import annotations

import dataclasses
import hashlib
import io
import json
import logging
import math
import pickle
from collections.abc import Callable, Mapping
from enum import Enum
from pathlib import Path, PurePath
from types import MappingProxyType

import numpy as np

from .. import __version__
from ..io.files import write_atomic

log = logging.getLogger(__name__)


def canonical(value):
    """A JSON-ready canonical form of settings (dataclasses, mappings, sequences, arrays).

    Floats are written with ``repr`` (exact round trip); arrays by shape, dtype and SHA-256 of
    their bytes; paths by name (a key that must follow a file's contents hashes its bytes).
    """
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return {"__type__": type(value).__name__,
                **{f.name: canonical(getattr(value, f.name))
                   for f in dataclasses.fields(value)}}
    if isinstance(value, Mapping):
        return {str(k): canonical(v) for k, v in sorted(value.items(), key=lambda kv: str(kv[0]))}
    if isinstance(value, list | tuple):
        return [canonical(v) for v in value]
    if isinstance(value, np.ndarray):
        data = np.ascontiguousarray(value)
        return {"__array__": list(data.shape), "dtype": str(data.dtype),
                "sha256": hashlib.sha256(data.tobytes()).hexdigest()}
    if isinstance(value, Enum):
        return value.value
    if isinstance(value, PurePath):  # by name, not content: a file's key must hash its bytes
        return {"__path__": value.as_posix()}
    if isinstance(value, bool | int | str) or value is None:
        return value
    if isinstance(value, float | np.floating):
        x = float(value)
        return repr(x) if math.isfinite(x) else str(x)
    if isinstance(value, np.integer):
        return int(value)
    raise TypeError(f"settings_key: cannot hash a {type(value).__name__}")


def settings_key(*parts, length: int = 16) -> str:
    """Hex key of the settings a stage depends on (and the software version).

    Parameters
    ----------
    parts
        Settings dataclasses, upstream keys (str) and plain values.
    length : int
        Hex digits kept of the SHA-256.
    """
    text = json.dumps([__version__, [canonical(p) for p in parts]], sort_keys=True,
                      separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()[:length]


def _rebuild_proxy(items: dict) -> MappingProxyType:
    return MappingProxyType(items)


class _Pickler(pickle.Pickler):
    def reducer_override(self, obj):
        if isinstance(obj, MappingProxyType):
            return _rebuild_proxy, (dict(obj),)
        return NotImplemented


def dumps(obj) -> bytes:
    """Pickle ``obj`` (highest protocol), mapping proxies included."""
    buf = io.BytesIO()
    _Pickler(buf, protocol=pickle.HIGHEST_PROTOCOL).dump(obj)
    return buf.getvalue()


def loads(data: bytes):
    """Inverse of :func:`dumps`."""
    return pickle.loads(data)


def is_complete(value, depth: int = 3) -> bool:
    """Whether every field of a dataclass result (and of the dataclasses in its fields, down to
    ``depth`` levels) is set.

    A pickle restores an instance's ``__dict__`` as it was stored, so a result cached by an
    older version of a stage class lacks the fields added since (the keys hash the settings and
    the version string, not the classes) and would fail only when the field is read. Such a
    file counts as missing and is recomputed.
    """
    if depth < 0 or not dataclasses.is_dataclass(value) or isinstance(value, type):
        return True
    state = getattr(value, "__dict__", None)
    for f in dataclasses.fields(value):
        if state is not None and f.name not in state:
            return False
        if not is_complete(getattr(value, f.name, None), depth - 1):
            return False
    return True


@dataclasses.dataclass(frozen=True)
class StageStore:
    """The cache folder of a run: one pickle per (stage, settings key).

    Attributes
    ----------
    folder : Path
        ``<run>/cache``; created by :meth:`create`.
    report : callable, optional
        ``report(message)``: one line for each stored result that exists but cannot be used
        (unreadable or stale, see :meth:`load`) and is therefore recomputed.
    """

    folder: Path
    report: Callable[[str], None] | None = dataclasses.field(default=None, compare=False,
                                                             repr=False)

    @classmethod
    def create(cls, run_dir, report: Callable[[str], None] | None = None) -> StageStore:
        """The store of a run folder, created if needed; temporary files that a killed run
        left behind (``.<name>.*.tmp``, never read as results) are removed. ``report``: see
        the attributes."""
        folder = Path(run_dir) / "cache"
        folder.mkdir(parents=True, exist_ok=True)
        for stale in folder.glob(".*.tmp"):
            stale.unlink(missing_ok=True)
        return cls(folder, report)

    def path(self, stage: str, key: str) -> Path:
        return self.folder / f"{stage}-{key}.pkl"

    def has(self, stage: str, key: str) -> bool:
        return self.path(stage, key).is_file()

    def load(self, stage: str, key: str):
        """The stored result, or None when missing, unreadable (a damaged file) or stale (a
        dataclass pickled before a field was added: see :func:`is_complete`); an unusable file
        is reported through ``report`` (``cache: cache/<stage>-<key>.pkl unreadable (damaged
        or from an older version), recomputing``)."""
        path = self.path(stage, key)
        value = _read(path)
        if value is None and self.report is not None and path.exists():
            self.report(f"cache: {self.folder.name}/{path.name} unreadable (damaged or "
                        f"from an older version), recomputing")
        return value

    def save(self, stage: str, key: str, value) -> Path:
        return write_atomic(self.path(stage, key), dumps(value))

    def checkpoint_path(self, stage: str, key: str) -> Path:
        """``<run>/cache/<stage>-<key>.partial``: the saved progress of a stage that has not
        finished (never read as its result)."""
        return self.folder / f"{stage}-{key}.partial"

    def load_checkpoint(self, stage: str, key: str):
        """The stage's saved progress, or None when missing, unreadable or stale (as
        :meth:`load`)."""
        return _read(self.checkpoint_path(stage, key))

    def save_checkpoint(self, stage: str, key: str, value) -> Path:
        """Store the stage's progress atomically (replacing the previous checkpoint)."""
        return write_atomic(self.checkpoint_path(stage, key), dumps(value))

    def drop_checkpoint(self, stage: str, key: str) -> None:
        """Remove the stage's saved progress (once its result is stored), if any."""
        self.checkpoint_path(stage, key).unlink(missing_ok=True)

    def get_or_compute(self, stage: str, key: str, compute: Callable[[], object]):
        """``(value, reused)``: the stored result, or ``compute()`` stored now."""
        value = self.load(stage, key)
        if value is not None:
            log.debug("cache: %s %s reused", stage, key)
            return value, True
        log.debug("cache: %s %s computed", stage, key)
        value = compute()
        self.save(stage, key, value)
        return value, False


def _read(path: Path):
    """The pickle at ``path``, or None when missing, unreadable or stale (:func:`is_complete`)."""
    try:
        value = loads(path.read_bytes())
    except (OSError, EOFError, pickle.UnpicklingError, AttributeError, ImportError,
            TypeError, ValueError):
        return None
    return value if is_complete(value) else None
