"""Atomic file writing, used by every module that writes a result.

A file is written to a temporary file in the destination folder, then moved over the
destination with :func:`os.replace` (atomic on POSIX and Windows within one file system), so a
reader never sees a half-written file and an interrupted run leaves either the old file or the
new one, never a truncated one.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path


def write_atomic(path, data: bytes | str) -> Path:
    """Write ``data`` (bytes, or text encoded as UTF-8) to ``path`` atomically.

    The file gets the permissions of a newly created file (``0666`` less the umask), not the
    ``0600`` of :func:`tempfile.mkstemp`. Returns ``path`` as a :class:`~pathlib.Path`.
    """
    path = Path(path)
    raw = data.encode() if isinstance(data, str) else data
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        mask = os.umask(0)
        os.umask(mask)
        os.fchmod(fd, 0o666 & ~mask)  # mkstemp's 0600 would survive the replace
        with os.fdopen(fd, "wb") as handle:
            handle.write(raw)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
    return path
