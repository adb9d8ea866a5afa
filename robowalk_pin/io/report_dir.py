"""Report directories: ``--out`` may create or reuse one, never overwrite someone else's folder.

A directory the toolkit writes a report into carries the marker file ``.robowalk-report`` (JSON: the
command and the package version). :func:`prepare_report_dir` accepts a path that does not exist
(created), an empty directory, or a directory with the marker; anything else — a file, a non-empty
folder without the marker (a home directory, a data folder, a source tree) — is refused with an
:class:`OutputDirectoryError`, before any computation has written a byte.

A report is replaced whole (:func:`replace_report`): written into a staging folder beside ``--out``
and swapped in at the end, under a lock file beside it (:class:`ReportLock`) that refuses a second
concurrent writer; an interrupted run leaves the previous complete report or the new one.
"""

from __future__ import annotations

import contextlib
import errno
import hashlib
import json
import os
import shutil
import sys
import tempfile
from collections.abc import Callable, Iterable, Iterator
from pathlib import Path

from ..errors import OutputDirectoryError, OutputFileError, ReportLockedError
from .atomic import atomic_write_text

__all__ = [
    "DIGESTS", "MARKER", "MANIFEST", "ReportLock", "check_output_file", "check_report_dir", "is_report_dir",
    "lock_path", "mark_report_dir", "pid_alive", "prepare_report_dir", "record_digests", "recover_report_dir",
    "replace_report",
]

#: The marker file of a report directory.
MARKER = ".robowalk-report"


def is_report_dir(path: str | os.PathLike[str]) -> bool:
    """True if ``path`` is a directory with the :data:`MARKER` file."""
    return (Path(path) / MARKER).is_file()


def check_report_dir(path: str | os.PathLike[str]) -> Path:
    """Refuse ``path`` unless it is new, an empty directory or a report directory; creates nothing.

    Commands call it before computing, and :func:`prepare_report_dir` when they write.

    Raises:
        OutputDirectoryError: ``path`` is a file, or a non-empty directory without the marker.
    """
    out = Path(path)
    if out.exists() and not out.is_dir():
        raise OutputDirectoryError(f"--out {out}: exists and is not a directory")
    if out.is_dir() and not is_report_dir(out) and any(out.iterdir()):
        raise OutputDirectoryError(
            f"--out {out}: refusing to write into a non-empty directory that is not a robowalk report directory "
            f"(no {MARKER} file); choose a new or empty directory, or one a robowalk command wrote")
    return out


def prepare_report_dir(path: str | os.PathLike[str], command: str) -> Path:
    """Make ``path`` a report directory for ``command``, or refuse (module docstring).

    Args:
        path: the ``--out`` directory.
        command: the command writing the report (recorded in the marker), e.g. ``"compare"``.

    Returns:
        The directory (created if needed, marker written).

    Raises:
        OutputDirectoryError: ``path`` is a file, or a non-empty directory without the marker, or
            cannot be created.
    """
    return mark_report_dir(check_report_dir(path), command)


def mark_report_dir(path: str | os.PathLike[str], command: str) -> Path:
    """Create ``path`` if needed and write its :data:`MARKER` (no check: for API callers that own it).

    Raises:
        OutputDirectoryError: the directory cannot be created or written.
    """
    from .._version import __version__

    out = Path(path)
    try:
        out.mkdir(parents=True, exist_ok=True)
        if not is_report_dir(out):
            atomic_write_text(out / MARKER, json.dumps({"command": command, "robowalk_pin": __version__}) + "\n")
    except OSError as exc:
        raise OutputDirectoryError(f"--out {out}: cannot create the report directory: {exc.strerror or exc}") from None
    return out


# ---------------------------------------------------------------------------------------------- one whole report
#: Suffix of the lock file beside a report directory ``D``: ``.D.robowalk-lock`` in D's parent.
LOCK_SUFFIX = ".robowalk-lock"
#: Infix of the staging folder beside ``D`` a report is written into before it is swapped in.
STAGING_INFIX = ".robowalk-new-"
#: Infix of the previous report while it is swapped out (removed after the swap).
OLD_INFIX = ".robowalk-old-"
#: The manifest in a finished report: the run id and the SHA-256 of every file (written last, before the swap).
MANIFEST = ".robowalk-manifest.json"
#: Digests a writer took while it wrote (a streamed trial's tables, gigabytes): :func:`record_digests`.
DIGESTS = ".robowalk-digests.json"


def record_digests(staging: Path, digests: dict[str, str]) -> None:
    """Hand :func:`write_manifest` the SHA-256 of files of ``staging`` taken while they were written.

    ``digests``: file name (relative to ``staging``) → hex digest. Each is recorded with the file's size and
    modification time now; :func:`write_manifest` uses it only if both are unchanged, else hashes the file, and
    removes the record (it is never part of the report).
    """
    entries = {}
    for name, digest in digests.items():
        st = (Path(staging) / name).stat()
        entries[name] = [st.st_size, st.st_mtime_ns, digest]
    atomic_write_text(Path(staging) / DIGESTS, json.dumps(entries) + "\n")


def lock_path(path: str | os.PathLike[str]) -> Path:
    """The lock file of the report directory ``path`` (a hidden sibling, so it survives the swap).

    Symbolic links are resolved: two paths to one folder share one lock.
    """
    out = Path(path).resolve()
    return out.parent / f".{out.name}{LOCK_SUFFIX}"


def pid_alive(pid: int) -> bool:
    """Whether process ``pid`` exists (a zombie counts as dead)."""
    if pid <= 0:
        return False
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    try:
        with open(f"/proc/{pid}/stat", encoding="ascii") as fh:
            return fh.read().rsplit(")", 1)[1].split()[0] != "Z"
    except (OSError, IndexError):
        return True


class ReportLock:
    """An exclusive lock on a report directory: a lock file holding the writer's pid.

    Taken with ``flock`` where the system has it (the kernel drops it when the process dies, also by
    SIGKILL); the pid in the file names the holder in the refusal and, without ``flock``, decides: a lock
    whose pid is not a live process is stale and taken over.

    Raises (on :meth:`acquire`):
        ReportLockedError: a live process holds the lock.
    """

    def __init__(self, path: str | os.PathLike[str]):
        self.path = lock_path(path)
        self.out = Path(path)
        self._fd: int | None = None

    def _refuse(self, pid: str) -> ReportLockedError:
        return ReportLockedError(f"--out {self.out}: another robowalk process (pid {pid or '?'}) is writing this "
                                 f"report; wait for it to finish (lock file {self.path})")

    def acquire(self) -> ReportLock:
        """Take the lock or raise :class:`~robowalk_pin.errors.ReportLockedError` (one line)."""
        try:
            import fcntl
        except ImportError:  # pragma: no cover - not POSIX
            fcntl = None
        self.path.parent.mkdir(parents=True, exist_ok=True)
        for _ in range(20):
            fd = os.open(self.path, os.O_RDWR | os.O_CREAT, 0o644)
            try:
                if fcntl is not None:
                    try:
                        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
                    except OSError:
                        raise self._refuse(os.pread(fd, 32, 0).decode("ascii", "replace").strip()) from None
                else:  # pragma: no cover
                    held = os.pread(fd, 32, 0).decode("ascii", "replace").strip()
                    if held.isdigit() and int(held) != os.getpid() and pid_alive(int(held)):
                        raise self._refuse(held)
                try:
                    same = os.fstat(fd).st_ino == os.stat(self.path).st_ino
                except FileNotFoundError:
                    same = False
                if not same:  # the holder removed the file after we opened it: take the new one
                    os.close(fd)
                    continue
                os.ftruncate(fd, 0)
                os.pwrite(fd, f"{os.getpid()}\n".encode("ascii"), 0)
                os.fsync(fd)
                self._fd = fd
                return self
            except BaseException:
                if self._fd is None:
                    os.close(fd)
                raise
        raise self._refuse("?")  # pragma: no cover - the file kept changing under us

    def release(self) -> None:
        """Remove the lock file and drop the lock (idempotent)."""
        if self._fd is None:
            return
        try:
            os.unlink(self.path)
        except OSError:
            pass
        os.close(self._fd)
        self._fd = None

    def __enter__(self) -> ReportLock:
        return self.acquire()

    def __exit__(self, *exc) -> None:
        self.release()


def _exchange(a: Path, b: Path) -> bool:
    """Atomically swap the directories ``a`` and ``b`` (Linux ``renameat2(RENAME_EXCHANGE)``); False if unsupported."""
    if not sys.platform.startswith("linux"):
        return False
    import ctypes

    try:
        libc = ctypes.CDLL(None, use_errno=True)
        fn = libc.renameat2
    except (OSError, AttributeError):
        return False
    at_fdcwd, rename_exchange = -100, 2
    fn.argtypes = [ctypes.c_int, ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_uint]
    if fn(at_fdcwd, os.fsencode(a), at_fdcwd, os.fsencode(b), rename_exchange) == 0:
        return True
    err = ctypes.get_errno()
    if err in (errno.ENOSYS, errno.EINVAL, errno.ENOTSUP):
        return False
    raise OSError(err, os.strerror(err), str(a))


def recover_report_dir(path: str | os.PathLike[str]) -> None:
    """Finish or undo a swap a killed writer left half done, and remove its staging folders.

    Only folders named after ``path`` with the staging/old infixes *and* a robowalk marker are touched (or a
    staging folder that is empty or holds only its marker's temporary file: a writer killed while marking it).
    When ``path`` is missing and an old report is beside it (killed between the two renames of the
    fallback swap), the old report is put back.
    """
    out = Path(path).absolute()
    if not out.parent.is_dir():
        return
    prefix_new, prefix_old = f".{out.name}{STAGING_INFIX}", f".{out.name}{OLD_INFIX}"
    olds = sorted(p for p in out.parent.iterdir() if p.name.startswith(prefix_old) and is_report_dir(p))
    if not out.exists() and olds:
        os.rename(olds[-1], out)
        olds = olds[:-1]
    for p in out.parent.iterdir():
        if (p.name.startswith(prefix_new) or p in olds) and p.is_dir() and (is_report_dir(p) or _unmarked_staging(p)):
            shutil.rmtree(p, ignore_errors=True)


def _unmarked_staging(folder: Path) -> bool:
    """True if ``folder`` is empty or holds only the temporary file of its marker (killed while being marked)."""
    marker_tmp = f"{MARKER}."
    return all(f.name.startswith(f".{marker_tmp}") and f.name.endswith(".tmp") and f.is_file()
               for f in folder.iterdir())


#: Reports of at least this many bytes are hashed by a thread pool (:func:`write_manifest`).
_THREADED_DIGEST_BYTES = 64 * 2**20


def write_manifest(staging: Path, run_id: str) -> None:
    """Record ``run_id`` and the SHA-256 of every file of the finished report in :data:`MANIFEST`.

    Files are read in blocks (a streamed trial's tables are gigabytes), several at a time (the hash releases
    the interpreter lock); a digest the writer recorded (:func:`record_digests`) is taken as it is when the
    file's size and modification time are unchanged. Reports under :data:`_THREADED_DIGEST_BYTES` are hashed
    in this thread (starting a pool costs more than it saves there).
    """
    known = {}
    if (staging / DIGESTS).is_file():
        known = json.loads((staging / DIGESTS).read_text(encoding="utf-8"))
        (staging / DIGESTS).unlink()

    def digest(f: Path) -> str:
        st, entry = f.stat(), known.get(f.relative_to(staging).as_posix())
        if entry is not None and entry[0] == st.st_size and entry[1] == st.st_mtime_ns:
            return entry[2]
        with open(f, "rb") as fh:
            return hashlib.file_digest(fh, "sha256").hexdigest()

    names = [f for f in sorted(staging.rglob("*")) if f.is_file() and f.name != MANIFEST]
    if sum(f.stat().st_size for f in names) < _THREADED_DIGEST_BYTES:  # a lab trial's report: no thread pool
        hashes = [digest(f) for f in names]
    else:
        from concurrent.futures import ThreadPoolExecutor

        with ThreadPoolExecutor(max_workers=max(1, min(4, os.cpu_count() or 1, len(names)))) as pool:
            hashes = list(pool.map(digest, names))
    files = {f.relative_to(staging).as_posix(): h for f, h in zip(names, hashes, strict=True)}
    atomic_write_text(staging / MANIFEST, json.dumps({"run": run_id, "files": files}, indent=1) + "\n")


@contextlib.contextmanager
def replace_report(path: str | os.PathLike[str], command: str) -> Iterator[Path]:
    """Write a report whole: yield a staging folder beside ``path``; on success swap it in for ``path``.

    Under a :class:`ReportLock` on ``path``: the staging folder ``.NAME.robowalk-new-PID-RAND`` is created
    and marked; the caller writes every file into it; then :data:`MANIFEST` is written (the run id and
    each file's SHA-256), what the user added to the previous report (entries its manifest does not list)
    is carried over, and the folder is swapped in — atomically by ``renameat2(RENAME_EXCHANGE)`` on
    Linux, else by two renames that :func:`recover_report_dir` completes if a kill falls between them —
    and the previous report is removed. An interrupted run (an exception, Ctrl-C, SIGTERM, SIGKILL)
    therefore leaves ``path`` holding the previous complete report or the new one, never a mix; its
    staging folder is removed at once, or (SIGKILL) by the next writer of ``path``.

    Raises:
        OutputDirectoryError: ``path`` is not new, empty or a report directory (:func:`check_report_dir`),
            or is (or contains) the current directory.
        ReportLockedError: another live process is writing ``path``.
    """
    out = Path(path)
    check_report_dir(out)
    with ReportLock(out):
        recover_report_dir(out.resolve())
        check_report_dir(out)
        target = out.resolve()  # a symlinked --out: the swap happens where it points, the link stays
        parent = target.parent
        if Path.cwd().resolve().is_relative_to(target):
            raise OutputDirectoryError(f"--out {out}: is the current directory or contains it; a report replaces "
                                       "its folder whole: give a folder outside the current directory")
        staging = Path(tempfile.mkdtemp(prefix=f".{target.name}{STAGING_INFIX}{os.getpid()}-", dir=parent))
        done = False
        try:
            os.chmod(staging, _dir_mode(out))  # mkdtemp makes it 0o700
            mark_report_dir(staging, command)
            yield staging
            write_manifest(staging, f"{os.getpid()}-{os.urandom(16).hex()}")
            _carry_user_files(target, staging)
            _fsync_tree(staging)
            if target.exists() and _exchange(staging, target):
                shutil.rmtree(staging, ignore_errors=True)  # now the previous report
            else:
                old = None
                if target.exists():
                    old = parent / f".{target.name}{OLD_INFIX}{os.getpid()}-{os.urandom(4).hex()}"
                    os.rename(target, old)
                os.rename(staging, target)
                if old is not None:
                    shutil.rmtree(old, ignore_errors=True)
            done = True
        finally:
            if not done:
                shutil.rmtree(staging, ignore_errors=True)


def _carry_user_files(old: Path, staging: Path) -> None:
    """Copy into ``staging`` what the user put into the previous report (entries its manifest does not list).

    Only a previous report with a :data:`MANIFEST` says which files are its own; without one (an empty
    folder, a report of an older version) nothing is carried. Files are hard-linked where possible.
    """
    manifest = old / MANIFEST
    if not manifest.is_file():
        return
    try:
        listed = set(json.loads(manifest.read_text(encoding="utf-8"))["files"])
    except (OSError, ValueError, KeyError, TypeError):
        return
    for item in old.iterdir():
        name = item.name
        if name in (MARKER, MANIFEST) or name in listed or any(f.startswith(f"{name}/") for f in listed):
            continue
        dest = staging / name
        if dest.exists() or dest.is_symlink():
            continue  # the new report has a file of that name: ours wins
        if item.is_dir() and not item.is_symlink():
            shutil.copytree(item, dest, symlinks=True)
        else:
            try:
                os.link(item, dest, follow_symlinks=False)
            except OSError:
                shutil.copy2(item, dest, follow_symlinks=False)


def _fsync_tree(root: Path) -> None:
    """Fsync every file and folder under ``root`` (best effort) so the swapped-in report is durable."""
    for f in root.rglob("*"):
        with contextlib.suppress(OSError):
            fd = os.open(f, os.O_RDONLY)
            try:
                os.fsync(fd)
            finally:
                os.close(fd)


def _dir_mode(out: Path) -> int:
    """The permission bits of the report folder: the previous report's, else 0o777 less the umask."""
    try:
        return out.stat().st_mode & 0o7777
    except OSError:
        pass
    umask = os.umask(0o022)
    os.umask(umask)
    return 0o777 & ~umask


def _same_file(a: Path, b: Path) -> bool:
    try:
        return a.resolve() == b.resolve() or (a.exists() and b.exists() and os.path.samefile(a, b))
    except OSError:
        return False


def check_output_file(path: str | os.PathLike[str], *, inputs: Iterable[object] = (),
                      ours: Callable[[Path], bool] | None = None, force: bool = False, option: str = "output") -> Path:
    """Refuse to write ``path`` over an input, or over a file robowalk did not write (the ``--out`` rule).

    Args:
        path: the file a command is about to write.
        inputs: the command's input files (paths; None and non-paths such as 'paper' are skipped).
        ours: recognises a file this command wrote before (its content carries a robowalk signature);
            None: any existing file counts as not ours.
        force: allow replacing an existing file that is not ours (never an input).
        option: the option named in the message, e.g. ``"--html"``.

    Returns:
        ``path`` as a Path.

    Raises:
        OutputFileError: ``path`` is an input, is a directory, or exists, is not ours and not ``force``.
    """
    out = Path(path)
    for item in inputs:
        if item is None or str(item) == "paper":
            continue
        if _same_file(out, Path(item)):
            raise OutputFileError(f"{option} {out}: is an input of this command ({item}); refusing to overwrite it")
    if out.is_dir():
        raise OutputFileError(f"{option} {out}: is a directory")
    if out.exists() and not force:
        try:
            mine = ours is not None and ours(out)
        except (OSError, ValueError):
            mine = False
        if not mine:
            hint = "; pass --force to replace it" if option != "--html" else "; choose another file name"
            raise OutputFileError(f"{option} {out}: exists and was not written by robowalk{hint}")
    return out
