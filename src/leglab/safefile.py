"""Safe writers: files replaced atomically, report folders swapped in whole.

Nothing the user made is replaced. A report folder is replaced only when everything in it is
what its manifest ``.leglab-report`` lists (each file's name, size and SHA-256, recorded when
leglab wrote the folder); a file or folder the user added, a changed file, or a manifest that
is not leglab's JSON is refused with one line naming the first such entry. A single file is
replaced only when leglab wrote it and it is unchanged since: every file :func:`atomic_write`
writes gets one JSON line (name, size, SHA-256) appended to a small per-folder ledger,
``.leglab-files``. The ledger is chosen over extended attributes (not on every file system,
lost by many copies) and over content markers (CSV, JSON and PNG have no comment): appends
of one short line with ``O_APPEND`` do not interleave between concurrent writers, a torn or
foreign line is ignored, and every failure mode (a kill between the rename and the append, a
lost ledger) makes leglab refuse, never replace. ``force=True`` (the CLI's ``--force``)
replaces a file leglab did not write. Symbolic links (dangling or not), FIFOs, devices and
sockets are never followed or replaced, and a write-protected file (no write permission bit)
is refused, with or without ``force``.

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
import hashlib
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

__all__ = ["MANIFEST", "LEDGER", "atomic_write", "write_folder", "check_folder_target", "check_file_target"]

MANIFEST = ".leglab-report"
"""Name of the manifest that marks a folder as written by leglab (so it may be replaced)."""

LEDGER = ".leglab-files"
"""Name of the per-folder ledger of the single files leglab wrote (so they may be replaced)."""

_TAG = ".leglab-tmp-"
_OLD = ".leglab-old-"  # an old report renamed aside by the non-Linux swap
_LEDGER_MAX = 4_000_000  # bytes of ledger read; a longer one is compacted on the next write
_FORCED: set[str] = set()  # absolute paths the caller allowed to replace (check_file_target(force=True))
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


def _digest(path: Path) -> tuple[int, str]:
    """Size (bytes) and SHA-256 (hex) of the regular file ``path``."""
    h, size = hashlib.sha256(), 0
    with open(path, "rb") as fh:
        while chunk := fh.read(1 << 20):
            h.update(chunk)
            size += len(chunk)
    return size, h.hexdigest()


def _in_temporary(folder: Path) -> bool:
    """True for a report folder leglab is building (its manifest covers its files)."""
    return _TAG in folder.name


def _ledger(folder: Path) -> dict[str, tuple[int, str]]:
    """The ledger of ``folder``: name -> (size, sha256) of the last write leglab recorded."""
    entries: dict[str, tuple[int, str]] = {}
    try:
        with open(folder / LEDGER, "rb") as fh:
            raw = fh.read(_LEDGER_MAX)
    except OSError:
        return entries
    for line in raw.splitlines():
        try:
            e = json.loads(line)
            name, size, digest = e["name"], e["size"], e["sha256"]
        except (ValueError, TypeError, KeyError):
            continue  # a torn or foreign line
        if isinstance(name, str) and isinstance(size, int) and isinstance(digest, str):
            entries[name] = (size, digest)
    return entries


def _record(target: Path) -> None:
    """Append ``target``'s name, size and SHA-256 to its folder's ledger (best effort: a
    missing entry only makes the next write refuse, never replace)."""
    folder = target.parent
    if _in_temporary(folder) or target.name in (LEDGER, MANIFEST):
        return
    with contextlib.suppress(OSError):
        size, digest = _digest(target)
        line = json.dumps({"name": target.name, "size": size, "sha256": digest}, ensure_ascii=True) + "\n"
        ledger = folder / LEDGER
        with contextlib.suppress(OSError):
            if os.lstat(ledger).st_size > _LEDGER_MAX // 2:  # compact: one line per name
                known = _ledger(folder)
                known[target.name] = (size, digest)
                text = "".join(json.dumps({"name": n, "size": z, "sha256": d}, ensure_ascii=True) + "\n"
                               for n, (z, d) in known.items())
                _replace_file(ledger, text.encode("ascii"), None)
                return
        flags = os.O_WRONLY | os.O_APPEND | os.O_CREAT | getattr(os, "O_NOFOLLOW", 0) | getattr(os, "O_CLOEXEC", 0)
        fd = os.open(ledger, flags, 0o666)
        try:
            os.write(fd, line.encode("ascii"))
        finally:
            os.close(fd)


_KINDS = ((stat.S_ISFIFO, "a FIFO"), (stat.S_ISCHR, "a character device"), (stat.S_ISBLK, "a block device"),
          (stat.S_ISSOCK, "a socket"))


def _check_existing(target: Path, force: bool) -> int | None:
    """Refuse what must not be replaced at ``target``; return the mode of an existing file."""
    try:
        st = os.lstat(target)
    except FileNotFoundError:
        return None
    if stat.S_ISLNK(st.st_mode):
        raise LeglabError(f"{target}: is a symbolic link; leglab neither follows nor replaces it (remove it or choose another path)")
    if stat.S_ISDIR(st.st_mode):
        raise LeglabError(f"{target}: is a directory; give a file name")
    if not stat.S_ISREG(st.st_mode):
        kind = next((k for test, k in _KINDS if test(st.st_mode)), "not a regular file")
        raise LeglabError(f"{target}: is {kind}; leglab writes only regular files (choose another path)")
    if not st.st_mode & 0o222 or not os.access(target, os.W_OK):
        raise LeglabError(f"{target}: is write-protected; leglab will not replace it (make it writable or choose another path)")
    if force or _in_temporary(target.parent) or os.path.abspath(target) in _FORCED:
        return stat.S_IMODE(st.st_mode)
    entry = _ledger(target.parent).get(target.name)
    try:
        ours = entry is not None and entry[0] == st.st_size and _digest(target) == entry
    except OSError:
        ours = False
    if not ours:
        raise LeglabError(f"{target}: exists and was not written by leglab (or was changed since); refusing to replace it "
                          "(give --force, choose another path or remove it)")
    return stat.S_IMODE(st.st_mode)


def _replace_file(target: Path, data: bytes, mode: int | None) -> None:
    """Write ``data`` to a temporary beside ``target``, fsync it and rename it over ``target``."""
    tmp = _tmp_name(target)
    fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_BINARY", 0) | getattr(os, "O_CLOEXEC", 0), 0o666)
    try:
        with open(fd, "wb") as fh:
            fh.write(data)
            fh.flush()
            if mode is not None:
                os.chmod(tmp, mode)
            os.fsync(fh.fileno())
        os.replace(tmp, target)
    except BaseException:
        _remove(tmp)
        raise


def atomic_write(path: str | os.PathLike[str], data: str | bytes, *, parents: bool = False, force: bool = False) -> Path:
    """Write ``data`` to the file ``path`` atomically: a reader sees the old file or the new one.

    Parameters
    ----------
    path : str or os.PathLike
        The file to write. Its folder must exist unless ``parents`` is true.
    data : str or bytes
        The content; text is encoded as UTF-8.
    parents : bool, optional
        Create the missing parent folders (with normal permissions).
    force : bool, optional
        Replace an existing regular file leglab did not write (or that changed since). A path
        given to :func:`check_file_target` with ``force=True`` is treated the same.

    Returns
    -------
    Path
        ``path`` as a :class:`~pathlib.Path`.

    Raises
    ------
    LeglabError
        If ``path`` is a directory or not a file name, its folder is missing, it is a symbolic
        link, FIFO, device or socket, a write-protected file, a file leglab did not write
        (without ``force``), or the system refuses the write (the message names the path and
        the reason).

    Notes
    -----
    The data goes to ``.<name>.leglab-tmp-<pid>-<random>`` beside the target, is fsynced and
    then renamed over the target with :func:`os.replace`; then its name, size and SHA-256 are
    appended to the folder's ledger ``.leglab-files``. A new file gets mode ``0o666`` less the
    umask; an existing file keeps its mode. The temporary is removed on any failure,
    including ``KeyboardInterrupt``. The check and the rename are two steps: a file put at
    the path between them by another program is replaced.
    """
    target = Path(path)
    try:
        if target.name in ("", ".", ".."):
            raise LeglabError(f"{target}: is a directory; give a file name" if target.is_dir() else
                              f"{target}: not a file name; give a file name")
        _ensure_parent(target, parents)
        mode = _check_existing(target, force)
        _replace_file(target, data.encode("utf-8") if isinstance(data, str) else data, mode)
    except OSError as exc:
        raise _error(target, "cannot write", exc) from None
    _fsync_dir(target.parent)
    _record(target)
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


def _aside_name(target: Path) -> Path:
    return target.with_name(f".{target.name[:200]}{_OLD}{os.getpid()}-{secrets.token_hex(6)}")


def _swap(tmp: Path, target: Path) -> Path | None:
    """Move the tree ``tmp`` to ``target``; return where the old tree now is (None if none)."""
    if not os.path.lexists(target):
        if not _renameat2(tmp, target, _RENAME_NOREPLACE):
            os.rename(tmp, target)
        return None
    if _renameat2(tmp, target, _RENAME_EXCHANGE):  # one atomic step: old report or new one, always
        return tmp
    # No atomic exchange (not Linux, old kernel, some file systems): the old report is renamed
    # aside under a name of its own (``.<name>.leglab-old-<pid>-<random>``), the new one renamed
    # in, the old one deleted. A kill between the two renames leaves no report at ``target``
    # but the whole old one aside; the next call for the target renames it back
    # (:func:`_recover_aside`) before anything else.
    aside = _aside_name(target)
    os.rename(target, aside)
    try:
        os.rename(tmp, target)
    except BaseException:
        os.rename(aside, target)
        raise
    return aside


def _asides(target: Path) -> list[Path]:
    prefix = f".{target.name[:200]}{_OLD}"
    with contextlib.suppress(OSError), os.scandir(target.parent) as entries:
        return sorted(Path(e.path) for e in entries if e.name.startswith(prefix))
    return []


def _recover_aside(target: Path) -> None:
    """After a run killed inside the non-Linux swap: put a leftover old report back at a
    missing ``target``, or remove it where the new report is in place (POSIX; a folder whose
    process still runs is left alone)."""
    if os.name != "posix":
        return
    prefix = f".{target.name[:200]}{_OLD}"
    for aside in _asides(target):
        pid = aside.name[len(prefix) :].partition("-")[0]
        if not (pid.isascii() and pid.isdigit()) or _alive(int(pid)):
            continue
        if os.path.lexists(target):
            _remove(aside)
        else:
            try:
                os.rename(aside, target)
            except OSError as exc:
                raise LeglabError(f"{target}: the previous report was left at {aside.name} by a killed run and cannot be "
                                  f"put back ({exc.strerror or exc}); rename it to {target.name} or remove it") from None


def _manifest_digests(target: Path) -> dict[str, tuple[int, str]] | None:
    """The files the manifest in ``target`` lists (name -> size, sha256), None if there is no
    manifest of leglab's (missing, not JSON, or without the expected fields)."""
    try:
        with open(target / MANIFEST, "rb") as fh:
            m = json.loads(fh.read(_LEDGER_MAX))
        digests = m["digests"]
        ok = m.get("tool") == "leglab" and isinstance(m.get("files"), list) and isinstance(digests, dict)
        out = {str(k): (int(v["size"]), str(v["sha256"])) for k, v in digests.items()} if ok else None
    except (OSError, ValueError, TypeError, KeyError, AttributeError):
        return None
    if out is None or any(type(v["size"]) is not int or not isinstance(v["sha256"], str) for v in digests.values()):
        return None
    return out


def _listed_dirs(listed: dict[str, tuple[int, str]]) -> set[str]:
    """Every folder (relative path) that holds a listed file."""
    dirs: set[str] = set()
    for rel in listed:
        parts = rel.split("/")[:-1]
        dirs.update("/".join(parts[: k + 1]) for k in range(len(parts)))
    return dirs


def _is_listed(full: Path, rel: str, listed: dict[str, tuple[int, str]]) -> bool:
    """True if ``full`` is a regular file the manifest lists with its size and SHA-256."""
    try:
        st = os.lstat(full)
        return rel in listed and stat.S_ISREG(st.st_mode) and st.st_size == listed[rel][0] and _digest(full) == listed[rel]
    except OSError:
        return False


def _foreign(target: Path) -> str | None:
    """The first entry (relative path) in the report folder ``target`` that its manifest does
    not list with the same size and SHA-256; ``MANIFEST`` itself if there is no manifest of
    leglab's; None if everything is leglab's. Symbolic links are never followed."""
    listed = _manifest_digests(target)
    if listed is None:
        return MANIFEST
    dirs = _listed_dirs(listed)
    for root, subdirs, files in os.walk(target):
        subdirs.sort()
        links = [d for d in subdirs if os.path.islink(os.path.join(root, d))]  # os.walk lists, never enters them
        for name in sorted(files) + links:
            rel = Path(root, name).relative_to(target).as_posix()
            if rel != MANIFEST and not _is_listed(Path(root, name), rel, listed):
                return rel
        for d in subdirs:
            if (rel := Path(root, d).relative_to(target).as_posix()) not in dirs:
                return rel + "/"
    return None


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
    if not empty:
        bad = _foreign(target)
        if bad == MANIFEST and not os.path.lexists(target / MANIFEST):
            raise LeglabError(f"{target}: exists and was not written by leglab; {_REFUSE}")
        if bad == MANIFEST:
            raise LeglabError(f"{target}: holds {MANIFEST!r}, which is not a manifest of leglab's (with file sizes and "
                              f"hashes); {_REFUSE}")
        if bad is not None:
            raise LeglabError(f"{target}: holds {bad!r}, which leglab did not write (or which changed since); {_REFUSE}")
    try:
        cwd = Path.cwd()
    except OSError:
        return
    if target.resolve() in (cwd, *cwd.parents):
        raise LeglabError(f"{target}: is the current folder or contains it; leglab will not replace it (choose another --out)")


NAME_MAX = 200
"""The longest file or folder name leglab writes (bytes): file systems allow 255, and a
temporary beside it needs a few more."""


def _check_name_length(target: Path) -> None:
    for part in target.parts:
        if len(os.fsencode(part)) > NAME_MAX:
            raise LeglabError(f"{str(target)[:60]}...: a name in this path is {len(os.fsencode(part))} bytes long; "
                              f"at most {NAME_MAX}")


def check_file_target(path: str | os.PathLike[str], *, parents: bool = False, force: bool = False) -> Path:
    """Fail early (before any work) if :func:`atomic_write` would refuse ``path``: a
    directory, an empty name, a missing parent folder, a symbolic link, FIFO or device, a
    write-protected file, or (unless ``force``) a file leglab did not write.

    With ``force=True`` the path is remembered for this process, so the writes that follow
    (by any leglab writer) may replace the file there."""
    target = Path(path)
    _check_name_length(target)
    if target.is_dir() and not target.is_symlink() or target.name in ("", ".", ".."):
        raise LeglabError(f"{target}: is a directory; give a file name")
    if not parents and not target.absolute().parent.is_dir():
        raise LeglabError(f"{target.absolute().parent}: no such directory (create it first)")
    try:
        _check_existing(target, force)
    except OSError as exc:
        raise _error(target, "cannot write", exc) from None
    if force:
        _FORCED.add(os.path.abspath(target))
    return target


def check_folder_target(target: str | os.PathLike[str], *, parents: bool = False) -> Path:
    """Fail early (before any work) if :func:`write_folder` would refuse ``target``: a file,
    a symbolic link, a folder holding anything leglab's manifest does not list, the current
    folder, or a missing parent. A report left aside by a killed run is put back first."""
    t = Path(os.path.abspath(target))
    _check_name_length(t)
    _recover_aside(t)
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
    digests = {rel: dict(zip(("size", "sha256"), _digest(folder / rel), strict=True)) for rel in files}
    from importlib import metadata  # on first use: start-up stays light

    try:
        version = metadata.version("leglab")
    except metadata.PackageNotFoundError:
        version = "unknown"
    created = datetime.now(UTC).isoformat(timespec="seconds")
    doc = {"tool": "leglab", "version": version, "created": created, "files": files, "digests": digests}
    atomic_write(folder / MANIFEST, json.dumps(doc, indent=2) + "\n")


def write_folder(target: str | os.PathLike[str], fill: Callable[[Path], None], *, parents: bool = False) -> Path:
    """Build a report folder beside ``target`` and swap it into place whole.

    Parameters
    ----------
    target : str or os.PathLike
        The report folder. It may be missing, an empty folder or a folder leglab wrote whose
        every entry its ``.leglab-report`` manifest lists with the same size and SHA-256;
        anything else is refused and left untouched.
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
    system without the exchange) the old report is renamed aside (``.<name>.leglab-old-...``),
    the new one renamed in and the old one deleted; a run killed between the two renames
    leaves the old report aside, and the next call for the target (or
    :func:`check_folder_target`) renames it back before anything else. Temporaries of killed runs are removed by the
    next call for the same target (POSIX; the pid in their name tells whether their process is
    gone; a process on another host sharing the folder is not seen).
    """
    out = Path(target)
    if out.name in ("", ".", ".."):
        out = out.resolve()
        if not out.name:
            raise LeglabError(f"{target}: not a folder name; give a folder name")
    try:
        _recover_aside(out)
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
