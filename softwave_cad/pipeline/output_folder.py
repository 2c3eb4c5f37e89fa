"""The output folder of a build: nothing of the user's is ever replaced or deleted (issue 13).

A build writes into its own temporary folder ``DIR/.<name>.tmp-<pid>-<random>`` holding a
marker file written at creation. Only when every stage and proof passed does the swap put
it at ``DIR/<name>``:

* ``DIR/<name>`` may be replaced only when it is an earlier build of the same design: a
  folder (not a symlink) whose ``manifest.json`` was written by softwave-cad for the same
  source file (or ``force``), holding no file the build did not write and, without
  ``force``, every file unchanged (size and sha256 of the manifest). Anything else - a
  user's folder, file, symlink or dangling symlink - is refused with exit 2, before any work
  and again at the swap.
* The swap renames the old build to ``DIR/.<name>.old-<pid>-<random>``, the new one into
  place, then removes the old one; if the second rename fails the old one is renamed back.
  SIGINT/SIGTERM are held during the two renames.
* A failed or interrupted build removes its own temporary folder and the parent folders it
  created (only if empty), never ``DIR`` or another build.
* Temporary or old folders of the tool left by a killed build are removed by the next build
  into ``DIR``: recognised by name *and* marker, and only when their process is gone.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
import re
import secrets
import shutil
import signal
import stat
import time
from collections.abc import Iterator
from pathlib import Path

from ..foundation.errors import InputError
from ..foundation.files import os_reason, short

TOOL = "softwave-cad"
MARKER = ".softwave-cad-build"   # JSON {tool, pid, design, created_utc}, written at creation
MANIFEST = "manifest.json"
_OWN_NAME = re.compile(r"^\.(?P<name>[A-Za-z0-9_][A-Za-z0-9_.-]*)\.(?:tmp|old)-(?P<pid>\d+)-"
                       r"[0-9a-f]{8}$")


def _p(path: object) -> str:
    """A path for a message: whole (paths are short), the tail of an absurdly long one."""
    text = str(path)
    return text if len(text) <= 400 else "..." + text[-400:]


def _refuse(path: Path, why: str) -> InputError:
    return InputError(f"{_p(path)}: {why}; nothing was written (move it away, or "
                      "choose another -o or design name)")


def _read_manifest(folder: Path) -> dict | None:
    p = folder / MANIFEST
    try:
        if not stat.S_ISREG(os.lstat(p).st_mode) or os.lstat(p).st_size > 50_000_000:
            return None
        man = json.loads(p.read_text())
    except (OSError, ValueError):
        return None
    return man if isinstance(man, dict) and man.get("tool") == TOOL else None


def _sha256(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def check_replaceable(final: Path, source: str | None, force: bool) -> None:
    """Refuse (exit 2, naming it) anything at ``final`` that is not an earlier build of the
    same design (see the module docstring); nothing there is fine.

    Raises:
        InputError: ``final`` is a symlink, a file, a folder of the user's, a build of
            another source file (without ``force``), or holds a file the build did not write.
    """
    if not os.path.lexists(final):
        return
    st = os.lstat(final)
    if stat.S_ISLNK(st.st_mode):
        raise _refuse(final, "is a symlink" + ("" if final.exists() else " (dangling)")
                      + ", not an earlier build")
    if not stat.S_ISDIR(st.st_mode):
        raise _refuse(final, "is a file of yours, not an earlier build")
    man = _read_manifest(final)
    if man is None:
        raise _refuse(final, f"is a folder without a {TOOL} {MANIFEST}, not an earlier build")
    recorded = man.get("source")
    if not force and recorded != source:
        what = f"of {short(recorded)}" if recorded else "without a recorded design file"
        raise _refuse(final, f"is a build {what}, not of {short(source)} "
                      "(pass --force to replace it)")
    files = {f.get("path"): f for f in man.get("files", []) if isinstance(f, dict)}
    allowed_dirs = {str(Path(p).parent) for p in files if p} | {"."}
    for dirpath, dirnames, filenames in os.walk(final):
        rel_dir = os.path.relpath(dirpath, final)
        for d in dirnames:
            rel = os.path.normpath(os.path.join(rel_dir, d))
            if os.path.islink(os.path.join(dirpath, d)) or not any(
                    a == rel or a.startswith(rel + os.sep) for a in allowed_dirs):
                raise _refuse(final / rel, "was not written by the earlier build")
        for f in filenames:
            rel = os.path.normpath(os.path.join(rel_dir, f))
            full = Path(dirpath) / f
            if rel in (MANIFEST, MARKER) and not os.path.islink(full):
                continue
            rec = files.get(rel)
            if rec is None or os.path.islink(full):
                raise _refuse(full, "was not written by the earlier build")
            if not force and (full.stat().st_size != rec.get("size_bytes")
                              or _sha256(full) != rec.get("sha256")):
                raise _refuse(full, "was changed since the earlier build (pass --force to "
                              "replace it)")


def _pid_alive(pid: int) -> bool:
    if pid <= 0:
        return False
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def remove_stale(out_root: Path) -> list[Path]:
    """Remove the tool's own temporary/old folders in ``out_root`` whose process is gone:
    name ``.<name>.tmp-<pid>-<hex8>`` or ``.<name>.old-<pid>-<hex8>``, a real folder, and
    the marker inside. Anything else is left alone. Returns the removed paths."""
    removed: list[Path] = []
    try:
        entries = list(os.scandir(out_root))
    except OSError:
        return removed
    for e in entries:
        m = _OWN_NAME.match(e.name)
        if not m or not e.is_dir(follow_symlinks=False):
            continue
        marker = Path(e.path) / MARKER
        try:
            info = json.loads(marker.read_text()) if not marker.is_symlink() else None
        except (OSError, ValueError):
            continue
        if not isinstance(info, dict) or info.get("tool") != TOOL:
            continue
        if _pid_alive(int(m.group("pid"))):
            continue
        shutil.rmtree(e.path, ignore_errors=True)
        removed.append(Path(e.path))
    return removed


def _unique(out_root: Path, name: str, kind: str) -> Path:
    for _ in range(100):
        cand = out_root / f".{name}.{kind}-{os.getpid()}-{secrets.token_hex(4)}"
        if not os.path.lexists(cand):
            return cand
    raise InputError(f"{out_root}: cannot find a free temporary name")  # pragma: no cover


def make_root(out_root: Path) -> list[Path]:
    """Create ``out_root`` and its missing parents; return the folders created (deepest
    first), so a failed build can remove exactly those, if empty.

    Raises:
        InputError: a parent is a file, or a folder cannot be created (read-only, full).
    """
    missing: list[Path] = []
    p = Path(os.path.abspath(out_root))
    while not os.path.lexists(p):
        missing.append(p)
        p = p.parent
    if not p.is_dir():
        raise InputError(f"-o {_p(out_root)}: {_p(p)} is not a folder")
    created: list[Path] = []
    for d in reversed(missing):
        try:
            os.mkdir(d)
        except FileExistsError:
            continue  # made meanwhile by someone else: not ours
        except OSError as exc:
            remove_created(created[::-1])
            raise InputError(f"-o {_p(out_root)}: cannot create {_p(d)} "
                             f"({os_reason(exc)})") from None
        created.append(d)
    return created[::-1]


def remove_created(created: list[Path]) -> None:
    """Remove the folders this build created (deepest first), each only if empty."""
    for d in created:
        try:
            os.rmdir(d)
        except OSError:
            break  # not empty (someone else's files) or gone: stop, keep the rest


def make_temp(out_root: Path, name: str) -> Path:
    """Create this build's temporary folder with its marker.

    Raises:
        InputError: ``out_root`` is read-only or full (one line).
    """
    tmp = _unique(out_root, name, "tmp")
    try:
        os.mkdir(tmp, 0o755)
        (tmp / MARKER).write_text(json.dumps({
            "tool": TOOL, "pid": os.getpid(), "design": name,
            "created_utc": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())}))
    except OSError as exc:
        shutil.rmtree(tmp, ignore_errors=True)
        raise InputError(f"-o {_p(out_root)}: cannot write the build there "
                         f"({os_reason(exc)})") from None
    return tmp


@contextlib.contextmanager
def _signals_held() -> Iterator[None]:
    """Hold SIGINT/SIGTERM (delivered afterwards) so the two renames are not split."""
    sigs = {signal.SIGINT, signal.SIGTERM}
    try:
        old = signal.pthread_sigmask(signal.SIG_BLOCK, sigs)
    except (AttributeError, ValueError, OSError):  # pragma: no cover - not POSIX
        yield
        return
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, old)


def swap_in(tmp: Path, final: Path, source: str | None, force: bool) -> None:
    """Put the finished build ``tmp`` at ``final``: check again what is there, rename it to
    a marked old name, rename ``tmp`` into place, remove the old one; on failure the old
    build is renamed back, so it is never left hidden.

    Raises:
        InputError: ``final`` is not replaceable (checked again now) or the rename failed.
    """
    check_replaceable(final, source, force)
    old: Path | None = None
    with _signals_held():
        try:
            if os.path.lexists(final):
                old = _unique(final.parent, final.name, "old")
                os.rename(final, old)
            os.rename(tmp, final)
        except OSError as exc:
            if old is not None and not os.path.lexists(final):
                os.rename(old, final)
            raise InputError(f"{_p(final)}: cannot put the build in place "
                             f"({os_reason(exc)}); the earlier build is unchanged") from None
    if old is not None:
        shutil.rmtree(old, ignore_errors=True)
