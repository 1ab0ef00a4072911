"""Output files: checked before any work, written atomically.

Every file the package writes (the CSV of a sweep, a figure, ...) goes through
:func:`atomic_file` or :func:`atomic_path`: the content goes to a temporary
file in the target's own directory (so that the final ``os.replace`` is a
rename within one file system), renamed onto the target only once complete
and flushed to disk.  On any failure -- an exception,
a ``KeyboardInterrupt`` (SIGINT), or the ``zener`` command's SIGTERM, which it
raises as :class:`Terminated` -- the temporary file is removed and the target
is left as it was: either the old file or none, never a truncated one.

The checks (:func:`check_file`, :func:`check_directory`, :func:`check_parent`)
let a caller refuse an unusable path before it starts the work, with a
ValueError that names the option -- a file name longer than its file system
takes (``PC_NAME_MAX``) included.  The temporary and probe names always fit:
a temporary's copy of the target's name is shortened as needed.  A write that
fails anyway (a full disk, an I/O error) raises :class:`OutputError`, naming
the target.  Nothing here knows any physics.
"""

from __future__ import annotations

import contextlib
import os
import secrets
import stat

__all__ = [
    "Terminated",
    "OutputError",
    "name_max",
    "check_name",
    "check_file",
    "check_directory",
    "check_parent",
    "atomic_file",
    "atomic_path",
    "write_table",
]

TEMP_PREFIX = ".zener-"  # temporary files: hidden, and named for whoever finds one
PROBE_PREFIX = ".zener-probe-"
TOKEN_BYTES = 6  # randomness of a temporary or probe name: 12 hex digits
TABLE_ROWS = 65536  # write_table: rows converted to Python objects at a time
NAME_MAX = 255  # longest file name, in bytes, where the file system does not say (POSIX's usual)


class Terminated(KeyboardInterrupt):
    """SIGTERM, raised by the ``zener`` command's handler.

    A subclass of KeyboardInterrupt, so every clean-up path written for
    Ctrl-C (the C core's cancel flag, temporary files, a cluster's futures)
    serves a SIGTERM as well.
    """


class OutputError(OSError):
    """Writing an output file failed (a full disk, an I/O error, ...).

    ``filename`` is the target (not the temporary file), ``errno`` and
    ``strerror`` those of the failure.  The target was left as it was.
    """

    def __str__(self) -> str:
        return f"cannot write {self.filename!r}: {self.strerror}"


def _describe(path) -> str:
    return repr(os.fspath(path))


def name_max(directory: str) -> int:
    """The longest file name, in bytes, the file system holding ``directory`` takes
    (``os.pathconf(directory, "PC_NAME_MAX")``; :data:`NAME_MAX` where it does not say)."""
    try:
        n = os.pathconf(directory, "PC_NAME_MAX")
    except (OSError, ValueError):
        return NAME_MAX
    return n if n > 0 else NAME_MAX


def _name_bytes(name: str) -> int:
    return len(os.fsencode(name))


def _fit(text: str, limit: int) -> str:
    """``text`` cut to at most ``limit`` bytes once encoded (whole characters only)."""
    while _name_bytes(text) > limit:
        text = text[:-1]
    return text


def check_name(option: str, directory: str, name: str, what: str = "file name") -> None:
    """ValueError naming ``option`` unless the file system of ``directory`` takes ``name``."""
    limit, n = name_max(directory), _name_bytes(name)
    if n > limit:
        shown = name if len(name) <= 40 else f"{name[:20]}...{name[-17:]}"
        raise ValueError(
            f"{option}: the {what} {shown!r} is {n} bytes long, more than the {limit} "
            f"the file system of {directory!r} takes (PC_NAME_MAX); choose a shorter name"
        )


def _temp_prefix(directory: str, name: str, option: str = "path") -> str:
    """The prefix of the temporary files for target ``name``: :data:`TEMP_PREFIX` and as much
    of the name as fits with the random part and the extension, so that the temporary's
    name is never longer than the file system takes; ValueError naming ``option`` if not
    even the extension fits (one of hundreds of characters)."""
    ext = os.path.splitext(name)[1]
    room = name_max(directory) - _name_bytes(f"{TEMP_PREFIX}.{'0' * 2 * TOKEN_BYTES}{ext}")
    if room < 0:
        raise ValueError(
            f"{option}: the extension of {name[:20]!r}... ({_name_bytes(ext)} bytes) leaves "
            f"no room for the name of a temporary file beside it; choose a shorter one"
        )
    return f"{TEMP_PREFIX}{_fit(name, room)}."


def _output_error(error: OSError, target: str) -> OutputError:
    """``error`` as an :class:`OutputError` naming ``target`` (not the temporary file)."""
    if isinstance(error, OutputError):
        return error
    return OutputError(error.errno, error.strerror or str(error), target)


def _new_empty_file(directory: str, prefix: str, suffix: str = "") -> str:
    """Create an empty file (mode 0o600) with a fresh random name in ``directory``.

    Not ``tempfile.mkstemp``: a Ctrl-C landing inside it just after the file is
    made leaves the file behind with nobody knowing its name; here the name is
    known before the file exists and removed on any interrupt.  OSError if the
    directory cannot be written.
    """
    for _ in range(100):
        path = os.path.join(directory, f"{prefix}{secrets.token_hex(TOKEN_BYTES)}{suffix}")
        try:
            os.close(os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600))
        except FileExistsError:
            continue  # someone else's: draw another name
        except OSError:
            raise
        except BaseException:  # interrupted once the file existed
            with contextlib.suppress(FileNotFoundError):
                os.unlink(path)
            raise
        return path
    raise FileExistsError(f"no free temporary name in {directory!r} after 100 draws")


def _probe(directory: str, option: str) -> None:
    """Raise ValueError unless a file can be created in ``directory`` (by creating one).

    ``os.access`` is not enough: it says yes to root on a read-only mount or in /proc.
    """
    try:
        os.unlink(_new_empty_file(directory, PROBE_PREFIX))
    except OSError as e:
        raise ValueError(
            f"{option}: cannot write in directory {directory!r}: {e.strerror or e}"
        ) from None


def check_parent(option: str, path) -> str:
    """The absolute ``path``, if its parent is an existing directory this process can write
    and its name is not longer than the parent's file system takes.

    The parent is never created: a mistyped path should fail, not grow a tree.
    """
    text = os.fspath(path)
    if not isinstance(text, str):
        text = os.fsdecode(text)
    if text == "":
        raise ValueError(f"{option} must be a path, got an empty string")
    full = os.path.abspath(text)
    parent = os.path.dirname(full)
    if not os.path.exists(parent):
        raise ValueError(
            f"{option}: directory {parent!r} does not exist (create it first), got {text!r}"
        )
    if not os.path.isdir(parent):
        raise ValueError(f"{option}: {parent!r} is not a directory, got {text!r}")
    _probe(parent, option)
    check_name(option, parent, os.path.basename(full))
    return full


def check_file(option: str, path, suffixes=None) -> str:
    """``path`` as the absolute path of a writable file, or ValueError naming ``option``.

    Not empty, not a directory, not an existing non-regular file (a device,
    a FIFO: renaming onto one would replace it), its directory existing and
    writable, its name within the file system's limit (with room for the
    extension and the random part of a temporary file's name), and ending in
    one of ``suffixes`` if given.  A symbolic link is followed: the file it
    points to is the one written.
    """
    full = check_parent(option, path)
    if os.path.isdir(full):
        raise ValueError(f"{option}: {os.fspath(path)!r} is a directory, not a file")
    target = os.path.realpath(full)
    if target != full:
        check_parent(option, target)
    if os.path.lexists(target) and not stat.S_ISREG(os.stat(target).st_mode):
        raise ValueError(f"{option}: {os.fspath(path)!r} exists and is not a regular file")
    if suffixes is not None and os.path.splitext(target)[1].lower() not in suffixes:
        raise ValueError(f"{option} must end in {', '.join(suffixes)}, got {os.fspath(path)!r}")
    _temp_prefix(*os.path.split(target), option)
    return target


def check_directory(option: str, path) -> str:
    """The absolute ``path`` of a directory to write files into: existing and writable,
    or absent with an existing writable parent (the caller creates it once all checks pass)."""
    full = check_parent(option, path)
    if os.path.exists(full):
        if not os.path.isdir(full):
            raise ValueError(f"{option}: {os.fspath(path)!r} exists and is not a directory")
        _probe(full, option)
    return full


def _file_mode(target: str) -> int:
    """Permissions for the new file: the old file's, or what ``open`` gives (0o666 - umask)."""
    try:
        return stat.S_IMODE(os.stat(target).st_mode)
    except FileNotFoundError:
        umask = os.umask(0)
        os.umask(umask)
        return 0o666 & ~umask


@contextlib.contextmanager
def atomic_path(path, option: str = "path", suffixes=None):
    """Context manager yielding a temporary path to write; renamed onto ``path`` on success.

    The temporary file is created (empty) in the target's directory and keeps
    the target's extension, so a writer that picks its format by name (e.g.
    matplotlib's ``savefig``) behaves as for the target.  On any exception,
    KeyboardInterrupt and :class:`Terminated` included, it is removed and the
    exception propagates (an OSError as :class:`OutputError`, naming the target);
    the target is untouched.  ``path`` is checked first with :func:`check_file`
    (ValueError naming ``option``).
    """
    target = check_file(option, path, suffixes)
    directory, name = os.path.split(target)
    prefix = _temp_prefix(directory, name, option)
    try:
        tmp = _new_empty_file(directory, prefix, os.path.splitext(name)[1])
    except OSError as e:
        raise _output_error(e, target) from e
    try:
        yield tmp
        with open(tmp, "rb+") as f:
            os.fsync(f.fileno())
        os.chmod(tmp, _file_mode(target))
        os.replace(tmp, target)
    except BaseException as e:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        if isinstance(e, OSError):
            raise _output_error(e, target) from e
        raise


@contextlib.contextmanager
def atomic_file(
    path, mode: str = "w", encoding: str | None = "utf-8", option: str = "path", suffixes=None
):
    """Context manager yielding an open file whose content replaces ``path`` once complete.

    As :func:`atomic_path`, with the file opened in ``mode`` ("w" or "wb"),
    flushed and synced before the rename.
    """
    if mode not in ("w", "wb"):
        raise ValueError(f"mode must be 'w' or 'wb', got {mode!r}")
    with atomic_path(path, option, suffixes) as tmp:
        with open(tmp, mode, encoding=None if "b" in mode else encoding) as f:
            yield f


def write_table(path, comments, columns: dict) -> None:
    """Write a CSV atomically: ``comments`` as ``# `` lines, a header row of the column
    names, then one row per element; floats with 17 significant digits (they read back
    exactly), everything else as ``str``.

    The columns are converted to Python lists (``tolist``), :data:`TABLE_ROWS` rows at a
    time (Python objects for every cell of a long table would take several times the
    memory of its arrays): indexing a NumPy string array element by element makes
    ``numpy.str_`` scalars, and with NumPy 2.4 a Ctrl-C or SIGTERM arriving while one is
    made is lost (the handler runs, its KeyboardInterrupt vanishes), so a long write
    could not be interrupted.
    """
    names = list(columns)
    values = [columns[n] for n in names]
    floats = [getattr(v, "dtype", None) is not None and v.dtype.kind == "f" for v in values]
    n = min((len(v) for v in values), default=0)
    with atomic_file(path, option="path") as f:
        f.write("".join(f"# {c}\n" for c in comments) + ",".join(names) + "\n")
        for start in range(0, n, TABLE_ROWS):
            rows = zip(*(v[start : start + TABLE_ROWS].tolist() for v in values))
            for row in rows:
                f.write(
                    ",".join(
                        f"{x:.17g}" if is_float else str(x) for x, is_float in zip(row, floats)
                    )
                    + "\n"
                )
