"""Safe writers: files replaced atomically, report folders swapped in whole.

Every temporary is a sibling of its target named ``.<name>.leglab-tmp-<pid>-<random>``, so a
rename never crosses file systems and a run that was killed leaves a temporary that the next
:func:`write_folder` for the same target recognises (its process is gone) and removes.
Files and folders get the user's normal permissions (``0o666``/``0o777`` less the umask; the
kernel applies the umask at creation, so it is never read or changed and no thread can race).
Errors are one-line :class:`~leglab.errors.LeglabError` messages that name the path.
"""

from __future__ import annotations

import contextlib
import ctypes
import errno
import functools
import json
import os
import platform
import secrets
import shutil
import stat
import sys
from collections.abc import Callable
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

from .errors import LeglabError

__all__ = ["MANIFEST", "atomic_write", "write_folder", "check_folder_target", "check_file_target"]

MANIFEST = ".leglab-report"
"""Name of the manifest that marks a folder as written by leglab (so it may be replaced)."""

_TAG = ".leglab-tmp-"
_REFUSE = "refusing to replace it (choose another --out or remove it)"
_AT_FDCWD, _RENAME_NOREPLACE, _RENAME_EXCHANGE = -100, 1, 2
_SYS_RENAMEAT2 = {"x86_64": 316, "aarch64": 276}  # for C libraries without a renameat2() wrapper


def _prefix(name: str) -> str:
    return f".{name[:200]}{_TAG}"  # keep the temporary's name under NAME_MAX (255)


def _tmp_name(target: Path) -> Path:
    return target.with_name(f"{_prefix(target.name)}{os.getpid()}-{secrets.token_hex(6)}")


def _error(path: Path, what: str, exc: OSError) -> LeglabError:
    return LeglabError(f"{path}: {what}: {exc.strerror or exc}")


def _remove(path: Path) -> None:
    """Remove a file or a tree, quietly (it is a temporary of ours)."""
    if path.is_dir() and not path.is_symlink():
        shutil.rmtree(path, ignore_errors=True)
    else:
        with contextlib.suppress(OSError):
            path.unlink()


def _fsync_dir(folder: Path) -> None:
    """Make a rename in ``folder`` durable (POSIX; best effort)."""
    if os.name == "posix":
        with contextlib.suppress(OSError):
            fd = os.open(folder, os.O_RDONLY)
            try:
                os.fsync(fd)
            finally:
                os.close(fd)


def _ensure_parent(target: Path, parents: bool) -> None:
    parent = target.parent
    if parent.is_dir():
        return
    if os.path.lexists(parent):
        raise LeglabError(f"{parent}: not a directory")
    if not parents:
        raise LeglabError(f"{parent}: no such directory (create it first)")
    parent.mkdir(parents=True, exist_ok=True)  # mode 0o777 less the umask


def atomic_write(path: str | os.PathLike[str], data: str | bytes, *, parents: bool = False) -> Path:
    """Write ``data`` to the file ``path`` atomically: a reader sees the old file or the new one.

    Parameters
    ----------
    path : str or os.PathLike
        The file to write. Its folder must exist unless ``parents`` is true.
    data : str or bytes
        The content; text is encoded as UTF-8.
    parents : bool, optional
        Create the missing parent folders (with normal permissions).

    Returns
    -------
    Path
        ``path`` as a :class:`~pathlib.Path`.

    Raises
    ------
    LeglabError
        If ``path`` is a directory or not a file name, its folder is missing, or the system
        refuses the write (the message names the path and the reason).

    Notes
    -----
    The data goes to ``.<name>.leglab-tmp-<pid>-<random>`` beside the target, is fsynced and
    then renamed over the target with :func:`os.replace`. A new file gets mode ``0o666`` less
    the umask; an existing file keeps its mode. The temporary is removed on any failure,
    including ``KeyboardInterrupt``.
    """
    target = Path(path)
    try:
        if target.is_dir():
            raise LeglabError(f"{target}: is a directory; give a file name")
        if target.name in ("", ".", ".."):
            raise LeglabError(f"{target}: not a file name; give a file name")
        _ensure_parent(target, parents)
        try:
            mode: int | None = stat.S_IMODE(os.stat(target).st_mode)
        except FileNotFoundError:
            mode = None
        tmp = _tmp_name(target)
        fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_BINARY", 0) | getattr(os, "O_CLOEXEC", 0), 0o666)
    except OSError as exc:
        raise _error(target, "cannot write", exc) from None
    try:
        with open(fd, "wb") as fh:
            fh.write(data.encode("utf-8") if isinstance(data, str) else data)
            fh.flush()
            if mode is not None:
                os.chmod(tmp, mode)
            os.fsync(fh.fileno())
        os.replace(tmp, target)
    except BaseException as exc:
        _remove(tmp)
        if isinstance(exc, OSError):
            raise _error(target, "cannot write", exc) from None
        raise
    _fsync_dir(target.parent)
    return target


@functools.cache
def _libc() -> ctypes.CDLL | None:
    try:
        return ctypes.CDLL(None, use_errno=True)
    except OSError:
        return None


def _renameat2(src: Path, dst: Path, flags: int) -> bool:
    """Linux ``renameat2(src, dst, flags)``; False where the OS or the file system lacks it."""
    libc = _libc() if sys.platform.startswith("linux") else None
    if libc is None:
        return False
    a, b = os.fsencode(src), os.fsencode(dst)
    if hasattr(libc, "renameat2"):
        rc = libc.renameat2(ctypes.c_int(_AT_FDCWD), a, ctypes.c_int(_AT_FDCWD), b, ctypes.c_uint(flags))
    elif platform.machine() in _SYS_RENAMEAT2:
        nr, at = ctypes.c_long(_SYS_RENAMEAT2[platform.machine()]), ctypes.c_long(_AT_FDCWD)
        rc = libc.syscall(nr, at, a, at, b, ctypes.c_long(flags))
    else:
        return False
    if rc == 0:
        return True
    err = ctypes.get_errno()
    if err in (errno.ENOSYS, errno.EINVAL, errno.EOPNOTSUPP):
        return False
    raise OSError(err, os.strerror(err), str(dst))


def _swap(tmp: Path, target: Path) -> Path | None:
    """Move the tree ``tmp`` to ``target``; return where the old tree now is (None if none)."""
    if not os.path.lexists(target):
        if not _renameat2(tmp, target, _RENAME_NOREPLACE):
            os.rename(tmp, target)
        return None
    if _renameat2(tmp, target, _RENAME_EXCHANGE):  # one atomic step: old report or new one, always
        return tmp
    # No atomic exchange (not Linux, old kernel, some file systems): between these two renames
    # there is no report at ``target``; a kill there leaves both trees under temporary names.
    aside = _tmp_name(target)
    os.rename(target, aside)
    try:
        os.rename(tmp, target)
    except BaseException:
        os.rename(aside, target)
        raise
    return aside


def _check_replaceable(target: Path) -> None:
    """Refuse a target that is a file, a symlink, a user's folder, or the folder we run in."""
    try:
        st = os.lstat(target)
    except FileNotFoundError:
        return
    except OSError as exc:
        raise LeglabError(f"{target}: cannot write the report: {exc.strerror or exc}") from None
    if stat.S_ISLNK(st.st_mode):
        raise LeglabError(f"{target}: exists and is a symbolic link; {_REFUSE}")
    if not stat.S_ISDIR(st.st_mode):
        raise LeglabError(f"{target}: exists and is a file, not a folder; {_REFUSE}")
    with os.scandir(target) as entries:
        empty = next(entries, None) is None
    if not empty and not (target / MANIFEST).is_file():
        raise LeglabError(f"{target}: exists and was not written by leglab; {_REFUSE}")
    try:
        cwd = Path.cwd()
    except OSError:
        return
    if target.resolve() in (cwd, *cwd.parents):
        raise LeglabError(f"{target}: is the current folder or contains it; leglab will not replace it (choose another --out)")


def check_file_target(path: str | os.PathLike[str], *, parents: bool = False) -> Path:
    """Fail early (before any work) if :func:`atomic_write` would refuse ``path``: a
    directory, an empty name or a missing parent folder."""
    target = Path(path)
    if target.is_dir() or target.name in ("", ".", ".."):
        raise LeglabError(f"{target}: is a directory; give a file name")
    if not parents and not target.absolute().parent.is_dir():
        raise LeglabError(f"{target.absolute().parent}: no such directory (create it first)")
    return target


def check_folder_target(target: str | os.PathLike[str], *, parents: bool = False) -> Path:
    """Fail early (before any work) if :func:`write_folder` would refuse ``target``: a file,
    a symbolic link, a user's non-empty folder, the current folder, or a missing parent."""
    t = Path(os.path.abspath(target))
    _check_replaceable(t)
    if not parents and not t.parent.is_dir():
        raise LeglabError(f"{t.parent}: no such directory (create it first)")
    return t


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except (OSError, OverflowError):
        return True  # e.g. another user's process
    return True


def _remove_stale(target: Path) -> None:
    """Remove ``.<name>.leglab-tmp-<pid>-*`` siblings whose process is gone (POSIX only)."""
    if os.name != "posix":
        return  # os.kill(pid, 0) would terminate the process on Windows
    prefix, stale = _prefix(target.name), list[Path]()
    with contextlib.suppress(OSError), os.scandir(target.parent) as entries:
        stale = [Path(e.path) for e in entries if e.name.startswith(prefix)]
    for path in stale:
        pid = path.name[len(prefix) :].partition("-")[0]
        if pid.isascii() and pid.isdigit() and not _alive(int(pid)):
            _remove(path)


def _write_manifest(folder: Path) -> None:
    files = sorted(rel for p in folder.rglob("*") if p.is_file() and (rel := p.relative_to(folder).as_posix()) != MANIFEST)
    from importlib import metadata  # on first use: start-up stays light

    try:
        version = metadata.version("leglab")
    except metadata.PackageNotFoundError:
        version = "unknown"
    created = datetime.now(UTC).isoformat(timespec="seconds")
    atomic_write(folder / MANIFEST, json.dumps({"tool": "leglab", "version": version, "created": created, "files": files}, indent=2) + "\n")


def write_folder(target: str | os.PathLike[str], fill: Callable[[Path], None], *, parents: bool = False) -> Path:
    """Build a report folder beside ``target`` and swap it into place whole.

    Parameters
    ----------
    target : str or os.PathLike
        The report folder. It may be missing, an empty folder or a folder leglab wrote (it has
        a ``.leglab-report`` manifest); anything else is refused and left untouched.
    fill : callable
        ``fill(folder)`` writes the report's files into the fresh temporary ``folder``.
    parents : bool, optional
        Create the missing parent folders (with normal permissions).

    Returns
    -------
    Path
        The report folder (resolved if ``target`` was ``.`` or ``..``).

    Raises
    ------
    LeglabError
        If ``target`` is a file, a symlink, a folder leglab did not write or the current folder,
        its parent is missing, or the system refuses a step. Exceptions from ``fill`` propagate
        (an ``OSError`` as a one-line ``LeglabError``); the temporary tree is removed.

    Notes
    -----
    On Linux an existing report is replaced by one ``renameat2(RENAME_EXCHANGE)``: at every
    moment ``target`` holds the old complete report or the new one. Elsewhere (or on a file
    system without the exchange) the old report is renamed aside and the new one renamed in,
    which leaves a short window with no report. Temporaries of killed runs are removed by the
    next call for the same target (POSIX; the pid in their name tells whether their process is
    gone; a process on another host sharing the folder is not seen).
    """
    out = Path(target)
    if out.name in ("", ".", ".."):
        out = out.resolve()
        if not out.name:
            raise LeglabError(f"{target}: not a folder name; give a folder name")
    try:
        _check_replaceable(out)
        _ensure_parent(out, parents)
        _remove_stale(out)
        tmp = _tmp_name(out)
        os.mkdir(tmp, 0o777)  # 0o777 less the umask
    except OSError as exc:
        raise _error(out, "cannot write the report", exc) from None
    try:
        fill(tmp)
        _write_manifest(tmp)
        _check_replaceable(out)  # again: fill may have taken long
        old = _swap(tmp, out)
    except BaseException as exc:
        _remove(tmp)
        if isinstance(exc, OSError):
            raise _error(out, "cannot write the report", exc) from None
        raise
    _fsync_dir(out.parent)
    if old is not None:
        _remove(old)
    return out


_MOVED = ("numba_cache_dir", "configure_numba_cache")


def __getattr__(name: str) -> Any:
    """numba's cache folder is set where the kernels are compiled now (:mod:`leglab._numba`)."""
    if name in _MOVED:
        import warnings

        warnings.warn(f"leglab.safefile.{name} is deprecated; numba's cache is set up by the kernel modules "
                      "(leglab._numba)", DeprecationWarning, stacklevel=2)
        from . import _numba

        return getattr(_numba, name)
    raise AttributeError(f"module 'leglab.safefile' has no attribute {name!r}")
