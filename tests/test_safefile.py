"""Safe writers: no user data is ever replaced, reports are swapped in whole, modes are normal."""

from __future__ import annotations

import errno
import json
import os
import platform
import stat
import subprocess
import sys
from collections.abc import Callable, Iterator
from pathlib import Path

import pytest

from leglab import safefile
from leglab._numba import configure_numba_cache, numba_cache_dir
from leglab.errors import LeglabError
from leglab.safefile import MANIFEST, atomic_write, write_folder

posix_only = pytest.mark.skipif(os.name != "posix", reason="POSIX modes and pids")


def writer(files: dict[str, str]) -> Callable[[Path], None]:
    def fill(folder: Path) -> None:
        for name, text in files.items():
            (folder / name).parent.mkdir(parents=True, exist_ok=True)
            (folder / name).write_text(text)

    return fill


def temporaries(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.iterdir() if ".leglab-tmp-" in p.name)


def contents(folder: Path) -> dict[str, str]:
    return {p.relative_to(folder).as_posix(): p.read_text() for p in folder.rglob("*") if p.is_file() and p.name != MANIFEST}


def is_report(folder: Path, files: dict[str, str]) -> bool:
    return folder.is_dir() and (folder / MANIFEST).is_file() and contents(folder) == files


@pytest.fixture(params=[0o022, 0o077], ids=["umask022", "umask077"])
def umask(request: pytest.FixtureRequest) -> Iterator[int]:
    old = os.umask(request.param)
    try:
        yield request.param
    finally:
        os.umask(old)


# -- write_folder: the data-loss cases first -------------------------------------------------


def test_a_users_folder_is_never_replaced(tmp_path: Path) -> None:
    d = tmp_path / "d"
    d.mkdir()
    (d / "notes.txt").write_text("my notes\n")
    with pytest.raises(LeglabError, match=r"d: exists and was not written by leglab; refusing to replace it \(choose another --out"):
        write_folder(d, writer({"a.csv": "1\n"}))
    assert contents(d) == {"notes.txt": "my notes\n"} and sorted(os.listdir(d)) == ["notes.txt"]
    assert temporaries(tmp_path) == []


def test_a_file_or_symlink_target_is_refused(tmp_path: Path) -> None:
    f = tmp_path / "out"
    f.write_text("precious\n")
    with pytest.raises(LeglabError, match="out: exists and is a file, not a folder; refusing"):
        write_folder(f, writer({"a.csv": "1\n"}))
    assert f.read_text() == "precious\n"
    report = write_folder(tmp_path / "rep", writer({"a.csv": "1\n"}))
    link = tmp_path / "link"
    link.symlink_to(report, target_is_directory=True)
    with pytest.raises(LeglabError, match="link: exists and is a symbolic link; refusing"):
        write_folder(link, writer({"b.csv": "2\n"}))
    assert link.is_symlink() and is_report(report, {"a.csv": "1\n"})
    assert temporaries(tmp_path) == []


def test_dot_is_the_current_folder(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    (tmp_path / "data.txt").write_text("keep\n")
    with pytest.raises(LeglabError, match=f"{tmp_path.resolve()}: exists and was not written by leglab"):
        write_folder(".", writer({"a.csv": "1\n"}))
    assert os.listdir(tmp_path) == ["data.txt"] and (tmp_path / "data.txt").read_text() == "keep\n"
    empty = tmp_path / "empty"
    empty.mkdir()
    monkeypatch.chdir(empty)  # replacing the folder we run in would leave us in a deleted one
    with pytest.raises(LeglabError, match="is the current folder or contains it"):
        write_folder(Path("."), writer({"a.csv": "1\n"}))
    assert os.listdir(empty) == [] and temporaries(tmp_path) == []


def test_new_and_empty_targets(tmp_path: Path) -> None:
    files = {"a.csv": "1\n", "figs/f.png": "png"}
    assert write_folder(tmp_path / "new", writer(files)) == tmp_path / "new"
    (tmp_path / "empty").mkdir()
    write_folder(tmp_path / "empty", writer(files))
    for name in ("new", "empty"):
        assert is_report(tmp_path / name, files)
    manifest = json.loads((tmp_path / "new" / MANIFEST).read_text())
    assert manifest["tool"] == "leglab" and manifest["files"] == ["a.csv", "figs/f.png"]
    assert {"version", "created"} <= manifest.keys()
    assert temporaries(tmp_path) == []


def test_a_leglab_report_is_replaced_whole(tmp_path: Path) -> None:
    write_folder(tmp_path / "rep", writer({"old.csv": "old\n", "both.csv": "old\n"}))
    write_folder(tmp_path / "rep", writer({"both.csv": "new\n"}))
    assert is_report(tmp_path / "rep", {"both.csv": "new\n"})
    assert temporaries(tmp_path) == []


def test_a_failure_in_fill_keeps_the_old_report(tmp_path: Path) -> None:
    rep = tmp_path / "rep"
    write_folder(rep, writer({"a.csv": "old\n"}))

    def failing(exc: BaseException) -> Callable[[Path], None]:
        def fill(folder: Path) -> None:
            (folder / "a.csv").write_text("half")
            raise exc

        return fill

    with pytest.raises(RuntimeError, match="boom"):
        write_folder(rep, failing(RuntimeError("boom")))
    with pytest.raises(KeyboardInterrupt):
        write_folder(rep, failing(KeyboardInterrupt()))
    with pytest.raises(LeglabError) as info:
        write_folder(rep, failing(OSError(errno.ENOSPC, "No space left on device", "x")))
    assert str(info.value) == f"{rep}: cannot write the report: No space left on device"
    assert is_report(rep, {"a.csv": "old\n"}) and temporaries(tmp_path) == []


@posix_only
def test_temporaries_of_a_killed_run_are_removed(tmp_path: Path) -> None:
    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()  # reaped: its pid names no process now
    stale = tmp_path / f".rep.leglab-tmp-{dead.pid}-abc123"
    (stale / "figs").mkdir(parents=True)
    (stale / "figs" / "f.png").write_text("half")
    stale_file = tmp_path / f".rep.leglab-tmp-{dead.pid}-def456"
    stale_file.write_text("half")
    live = tmp_path / f".rep.leglab-tmp-{os.getpid()}-live00"  # a run still going: left alone
    live.mkdir()
    other = tmp_path / f".report.leglab-tmp-{dead.pid}-abc123"  # another target's: left alone
    other.mkdir()
    write_folder(tmp_path / "rep", writer({"a.csv": "1\n"}))
    assert temporaries(tmp_path) == sorted([live.name, other.name])


def renameat2_works(tmp_path: Path) -> bool:
    a, b = tmp_path / "probe_a", tmp_path / "probe_b"
    a.mkdir()
    b.mkdir()
    try:
        return safefile._renameat2(a, b, 2)
    finally:
        a.rmdir()
        b.rmdir()


class Killed(BaseException):
    pass


@pytest.mark.parametrize("via", ["libc", "syscall"])
def test_the_exchange_is_atomic(tmp_path: Path, monkeypatch: pytest.MonkeyPatch, via: str) -> None:
    if via == "syscall":
        if platform.machine() not in safefile._SYS_RENAMEAT2 or safefile._libc() is None:
            pytest.skip("no renameat2 syscall number for this machine")
        real = safefile._libc()
        monkeypatch.setattr(safefile, "_libc", lambda: type("NoWrapper", (), {"syscall": staticmethod(real.syscall)})())
    if not renameat2_works(tmp_path):
        pytest.skip("no renameat2(RENAME_EXCHANGE) here")
    rep, old, new = tmp_path / "rep", {"a.csv": "old\n", "b.csv": "old\n"}, {"a.csv": "new\n"}
    write_folder(rep, writer(old))
    states: list[bool] = []

    def spy(fn: Callable[..., object]) -> Callable[..., object]:
        def call(*args: object) -> object:
            result = fn(*args)
            states.append(is_report(rep, old) or is_report(rep, new))
            return result

        return call

    for name in ("rename", "replace"):
        monkeypatch.setattr(os, name, spy(getattr(os, name)))
    monkeypatch.setattr(safefile, "_renameat2", spy(safefile._renameat2))

    def die(path: Path) -> None:  # the process is killed after the swap, before the old tree is deleted
        raise Killed

    monkeypatch.setattr(safefile, "_remove", die)
    with pytest.raises(Killed):
        write_folder(rep, writer(new))
    assert states and all(states)  # a complete report at every step
    assert is_report(rep, new)
    (left,) = temporaries(tmp_path)
    assert contents(tmp_path / left) == old  # the old tree, which the next run removes once we are gone


def test_without_the_exchange_two_renames_still_work(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(safefile, "_renameat2", lambda src, dst, flags: False)
    write_folder(tmp_path / "rep", writer({"a.csv": "old\n"}))
    write_folder(tmp_path / "rep", writer({"a.csv": "new\n"}))
    assert is_report(tmp_path / "rep", {"a.csv": "new\n"}) and temporaries(tmp_path) == []


def test_a_missing_parent(tmp_path: Path) -> None:
    with pytest.raises(LeglabError, match=f"^{tmp_path / 'no'}: no such directory \\(create it first\\)$"):
        write_folder(tmp_path / "no" / "rep", writer({"a.csv": "1\n"}))
    with pytest.raises(LeglabError, match=f"^{tmp_path / 'no'}: no such directory \\(create it first\\)$"):
        atomic_write(tmp_path / "no" / "f.txt", "x")
    assert os.listdir(tmp_path) == []
    write_folder(tmp_path / "no" / "rep", writer({"a.csv": "1\n"}), parents=True)
    assert atomic_write(tmp_path / "new" / "deep" / "f.txt", "x", parents=True).read_text() == "x"
    assert is_report(tmp_path / "no" / "rep", {"a.csv": "1\n"})


# -- atomic_write ------------------------------------------------------------------------------


@posix_only
def test_modes_follow_the_umask(tmp_path: Path, umask: int) -> None:
    f = atomic_write(tmp_path / "f.txt", "x")
    rep = write_folder(tmp_path / "rep", writer({"a.csv": "1\n"}))
    deep = atomic_write(tmp_path / "p" / "q" / "g.txt", b"y", parents=True)
    assert stat.S_IMODE(f.stat().st_mode) == 0o666 & ~umask
    assert stat.S_IMODE((rep / MANIFEST).stat().st_mode) == 0o666 & ~umask
    assert stat.S_IMODE(rep.stat().st_mode) == 0o777 & ~umask
    assert stat.S_IMODE(deep.parent.stat().st_mode) == 0o777 & ~umask


@posix_only
@pytest.mark.parametrize("mode", [0o600, 0o640, 0o755])
def test_an_existing_files_mode_is_kept(tmp_path: Path, mode: int) -> None:
    f = tmp_path / "f.txt"
    atomic_write(f, "old")  # a file leglab wrote: it may be replaced
    f.chmod(mode)
    atomic_write(f, "new")
    assert f.read_text() == "new" and stat.S_IMODE(f.stat().st_mode) == mode


def test_a_directory_or_no_name_is_refused(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    with pytest.raises(LeglabError, match=f"^{tmp_path}: is a directory; give a file name$"):
        atomic_write(tmp_path, "x")
    monkeypatch.chdir(tmp_path)
    with pytest.raises(LeglabError, match=r"^\.: is a directory; give a file name$"):
        atomic_write(Path("."), "x")
    with pytest.raises(LeglabError, match="not a file name"):
        atomic_write("missing/..", "x")
    assert os.listdir(tmp_path) == []


@pytest.mark.parametrize("exc", [OSError(errno.EACCES, "Permission denied"), KeyboardInterrupt()])
def test_a_failed_write_leaves_no_temporary(tmp_path: Path, monkeypatch: pytest.MonkeyPatch, exc: BaseException) -> None:
    f = tmp_path / "f.txt"
    f.write_text("old")

    def fail(*args: object) -> None:
        raise exc

    monkeypatch.setattr(os, "replace", fail)
    with pytest.raises(LeglabError if isinstance(exc, OSError) else KeyboardInterrupt) as info:
        atomic_write(f, "new", force=True)  # f was not written by leglab
    if isinstance(exc, OSError):
        assert str(info.value) == f"{f}: cannot write: Permission denied"
    assert f.read_text() == "old" and os.listdir(tmp_path) == ["f.txt"]


# -- numba's cache -----------------------------------------------------------------------------


def test_numba_cache_dir_without_platformdirs(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setitem(sys.modules, "platformdirs", None)  # import fails
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    assert numba_cache_dir() == tmp_path / "xdg" / "leglab" / "numba"
    monkeypatch.setenv("XDG_CACHE_HOME", "relative")  # not absolute: ignored, as the XDG spec says
    monkeypatch.setenv("HOME", str(tmp_path))
    assert numba_cache_dir() == tmp_path / ".cache" / "leglab" / "numba"


def test_numba_cache_dir_with_platformdirs(monkeypatch: pytest.MonkeyPatch) -> None:
    platformdirs = pytest.importorskip("platformdirs")
    assert numba_cache_dir() == Path(platformdirs.user_cache_dir("leglab", appauthor=False)) / "numba"


def test_configure_keeps_the_users_setting(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path / "mine"))
    configure_numba_cache()
    assert os.environ["NUMBA_CACHE_DIR"] == str(tmp_path / "mine")
    monkeypatch.delenv("NUMBA_CACHE_DIR")
    configure_numba_cache()
    assert os.environ["NUMBA_CACHE_DIR"] == str(numba_cache_dir())


def test_configure_works_before_numba_is_imported(tmp_path: Path) -> None:
    # Import leglab._numba without leglab/__init__, as the first kernel module would, before numba.
    code = (
        "import sys, types; pkg = types.ModuleType('leglab'); pkg.__path__ = [sys.argv[1]]; sys.modules['leglab'] = pkg\n"
        "from leglab._numba import configure_numba_cache, numba_cache_dir\n"
        "configure_numba_cache(); assert 'numba' not in sys.modules\n"
        "from numba.core import config; print(config.CACHE_DIR == str(numba_cache_dir()))\n"
    )
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"} | {"XDG_CACHE_HOME": str(tmp_path)}
    out = subprocess.run([sys.executable, "-c", code, str(Path(safefile.__file__).parent)], env=env, capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "True"


def test_importing_leglab_sets_nothing_and_the_first_kernel_module_sets_the_cache(tmp_path: Path) -> None:
    # numba imported first (by the user): the kernels decorated after leglab's first kernel module still cache in leglab's folder
    code = (
        "import os, leglab; assert 'NUMBA_CACHE_DIR' not in os.environ\n"
        "import numba\n"
        "from numba.core import config\n"
        "from leglab._numba import numba_cache_dir\n"
        "from leglab.linkage import assemble\n"
        "print(os.environ['NUMBA_CACHE_DIR'] == str(numba_cache_dir()) == config.CACHE_DIR)\n"
    )
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"} | {"XDG_CACHE_HOME": str(tmp_path)}
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "True"
    code = "import os, sys, leglab; print('NUMBA_CACHE_DIR' in os.environ, 'numba' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True)
    assert out.stdout.strip() == "False False", out.stderr


def test_the_old_cache_names_in_safefile_warn() -> None:
    with pytest.warns(DeprecationWarning, match="leglab._numba"):
        assert safefile.numba_cache_dir is numba_cache_dir
