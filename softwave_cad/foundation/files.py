"""Writing a user's files safely: never through a fixed temporary name, never over a file
without being told to, nothing half-written when the write fails.

Every function raises :class:`InputError` (exit 2) with one line naming the path and why.
"""

from __future__ import annotations

import errno
import os
import stat
import tempfile
from pathlib import Path

from .errors import InputError

_WHY = {errno.ENOSPC: "the disk is full", errno.EDQUOT: "the disk quota is exceeded",
        errno.EROFS: "the file system is read-only", errno.EACCES: "permission denied",
        errno.EPERM: "permission denied", errno.ENOENT: "the folder does not exist",
        errno.ENOTDIR: "a part of the path is not a folder", errno.EISDIR: "it is a folder"}


def short(value: object, limit: int = 80) -> str:
    """``repr(value)`` cut to ``limit`` characters (a 50 MB value is not echoed whole)."""
    text = repr(value)
    if len(text) <= limit:
        return text
    tail = f"...[{len(text)} chars]"
    return text[:max(limit - len(tail), 8)] + tail


def os_reason(exc: OSError) -> str:
    """A plain reason for an OS error (``the disk is full``), without errno numbers."""
    return _WHY.get(exc.errno or 0, exc.strerror or type(exc).__name__)


def require_regular_file(path: Path, field: str) -> Path:
    """``path`` must be an existing regular file (not a FIFO, device or folder: those hang or
    mislead a reader). Checked with ``stat`` before anything opens it."""
    p = Path(path)
    try:
        st = p.stat()
    except FileNotFoundError:
        raise InputError(f"`{field}` = {short(str(p))}: no such file") from None
    except OSError as exc:
        raise InputError(f"`{field}` = {short(str(p))}: cannot read ({os_reason(exc)})") from None
    if not stat.S_ISREG(st.st_mode):
        kind = "a folder" if stat.S_ISDIR(st.st_mode) else "not a regular file"
        raise InputError(f"`{field}` = {short(str(p))}: {kind}; a regular file is required")
    return p


def exists_or_link(path: Path) -> bool:
    """True when anything sits at ``path``, a dangling symlink included."""
    return os.path.lexists(path)


def write_new(path: Path, data: str | bytes, *, force: bool = False,
              field: str = "-o") -> Path:
    """Write ``data`` to ``path`` through an exclusive temporary file in the same folder.

    Without ``force`` an existing file (or symlink, or anything else) at ``path`` is refused
    and the write is a no-clobber link, so a file appearing meanwhile is not replaced either.
    With ``force`` the file is replaced atomically (a symlink is replaced, not written through).

    Raises:
        InputError: the path exists (no ``force``), is a folder, its folder is missing or
            unwritable, or the disk is full; nothing is left behind.
    """
    p = Path(path)
    if exists_or_link(p) and not force:
        raise InputError(f"`{field}` = {short(str(p))}: exists; pass --force to replace it")
    if p.is_dir() and not p.is_symlink():
        raise InputError(f"`{field}` = {short(str(p))}: is a folder")
    blob = data.encode() if isinstance(data, str) else data
    parent = p.parent if str(p.parent) else Path(".")
    try:
        fd, tmp_name = tempfile.mkstemp(prefix=f".{p.name[:40]}.", suffix=".tmp", dir=parent)
    except OSError as exc:
        raise InputError(f"`{field}` = {short(str(p))}: cannot write there "
                         f"({os_reason(exc)})") from None
    tmp = Path(tmp_name)
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(blob)
            fh.flush()
            os.fsync(fh.fileno())
        tmp.chmod(0o644)
        if force:
            os.replace(tmp, p)
        else:
            try:
                os.link(tmp, p)
            except FileExistsError:
                raise InputError(f"`{field}` = {short(str(p))}: exists; pass --force to "
                                 "replace it") from None
            except OSError:  # file systems without hard links: rename after a fresh check
                if exists_or_link(p):
                    raise InputError(f"`{field}` = {short(str(p))}: exists; pass --force "
                                     "to replace it") from None
                os.rename(tmp, p)
    except OSError as exc:
        raise InputError(f"`{field}` = {short(str(p))}: cannot write ({os_reason(exc)})") from None
    finally:
        if exists_or_link(tmp):
            tmp.unlink()
    return p


def backup_of(path: Path) -> Path:
    """Copy ``path`` to the first free ``path.bak``, ``path.bak1``, ... (never over a file)
    and return the copy's path."""
    p = Path(path)
    data = p.read_bytes()
    for i in range(1000):
        cand = p.with_name(f"{p.name}.bak{i or ''}")
        if not exists_or_link(cand):
            try:
                return write_new(cand, data, field="backup")
            except InputError:
                if exists_or_link(cand):  # taken meanwhile: try the next name
                    continue
                raise
    raise InputError(f"`backup` = {short(str(p))}: 1000 backups exist already")
