"""Writing output files: atomically (temporary file and rename), checked folders.

Nothing already written is lost or half-written: a file is replaced only once its new content
is complete, and a failed write leaves no temporary file behind.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

from .errors import ParameterError

__all__ = ["write_atomic", "check_output", "check_printable"]

#: Longest file name (one path component) the usual file systems take [bytes].
NAME_MAX = 255


def check_printable(text: str, what: str) -> None:
    """Refuse a file name with a control character (a newline, a tab, an escape, ...): legal
    on POSIX, but the name then breaks every line that prints it (the message that says what
    was written, a shell's listing), and it is nearly always a slip of quoting, not meant.

    Raises
    ------
    ParameterError
        Naming ``what``, the name as Python writes it, and the first such character.
    """
    bad = next((c for c in text if ord(c) < 32 or ord(c) == 127), None)
    if bad is not None:
        raise ParameterError(f"{what} = {text!r} holds the control character {bad!r}; "
                             "allowed: a file name of printable characters")


def _name(path, what: str, allowed: str) -> str:
    """The text of a file name given as a str or a path, not empty."""
    if not isinstance(path, str | os.PathLike):
        raise ParameterError(f"{what} = {path!r} is not a file name; allowed: {allowed}, as a "
                             "str or a pathlib.Path")
    text = os.fspath(path)
    if not text.strip():
        raise ParameterError(f"{what} = {text!r} is empty; allowed: {allowed}")
    return text


def check_output(path: str | Path, what: str = "output", suffixes=None, *,
                 probe: bool = True) -> Path:
    """Check, before any work, that ``path`` can be written: its folder exists and takes a new
    file, and it is no folder.

    Parameters
    ----------
    path : str or Path
        The output file.
    what : str
        How the message names it, e.g. ``"--out"``.
    suffixes : sequence of str, optional
        Allowed suffixes without the dot, e.g. ``("png", "svg")``.
    probe : bool, optional
        Create (and remove) an empty temporary file in the folder, so that a folder this user
        cannot write is refused before a long run, not after it. Default True.

    Returns
    -------
    Path
        The path.

    Raises
    ------
    ParameterError
        If the name is empty or holds a control character, the folder is missing or cannot
        be written, the path is a folder or a read-only file, or the suffix is not allowed.
    """
    text = _name(path, what, "a file name")
    check_printable(text, what)  # a name to write: one that reads back in a message
    if text.endswith(("/", os.sep)):
        raise ParameterError(f"{what} {text!r} ends in a path separator (a folder); allowed: "
                             "a file name")
    p = Path(text)
    if len(os.fsencode(p.name)) > NAME_MAX:
        raise ParameterError(f"{what}: the file name {p.name[:40]!r}... has "
                             f"{len(os.fsencode(p.name))} bytes; allowed: at most {NAME_MAX}")
    folder = p.parent if str(p.parent) else Path(".")
    if not folder.is_dir():
        why = "is a file, not a folder" if folder.exists() else "does not exist"
        raise ParameterError(f"{what} {text!r}: folder {str(folder)!r} {why}")
    if p.is_dir():
        raise ParameterError(f"{what} {text!r} is a folder; allowed: a file name")
    try:
        st = p.stat()
    except OSError:  # a new file (or a dangling link, written as its target)
        st = None
    if st is not None and not st.st_mode & 0o222:  # no write bit for anyone, as root too
        raise ParameterError(f"{what} {text!r} exists and is read-only; allowed: a writable "
                             "file (its write permission restored), or a new name")
    if suffixes is not None and p.suffix.lower().lstrip(".") not in suffixes:
        raise ParameterError(
            f"{what} {text!r}: the suffix must be one of {', '.join('.' + s for s in suffixes)}"
        )
    if probe:
        try:
            fd, tmp = tempfile.mkstemp(prefix=f".{p.name}.", suffix=".probe", dir=folder)
        except OSError as exc:
            raise ParameterError(f"{what} {text!r}: folder {str(folder)!r} cannot be written: "
                                 f"{exc.strerror or exc}; allowed: a folder this user can "
                                 "write") from None
        os.close(fd)
        Path(tmp).unlink(missing_ok=True)
    return p


def write_atomic(path: str | Path, text: str | bytes) -> None:
    """Write a file through a temporary file in the same folder and a rename.

    Parameters
    ----------
    path : str or Path
        The file to (re)place.
    text : str or bytes
        Its whole content.

    A symbolic link is kept: its target is written (the temporary file beside the target).
    An existing file keeps its permissions; a read-only one is refused (:func:`check_output`).

    Raises
    ------
    ParameterError
        If the folder does not exist or is not writable, or the file is read-only.
    """
    path = check_output(path, probe=False)  # the temporary file below is the probe
    if path.is_symlink():  # the link's target is written, and the link kept (review)
        path = Path(os.path.realpath(path))
    try:
        keep = path.stat().st_mode & 0o7777  # an existing file keeps its permissions
    except OSError:
        keep = None
    folder = path.parent if str(path.parent) else Path(".")
    mode = "wb" if isinstance(text, bytes) else "w"
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=folder)
    except OSError as exc:
        raise ParameterError(f"output {str(path)!r} cannot be written: {exc.strerror}") from None
    try:
        with os.fdopen(fd, mode) as fh:
            fh.write(text)
        if keep is None:
            umask = os.umask(0)
            os.umask(umask)
            keep = 0o666 & ~umask  # mkstemp makes 0600; give the usual mode of a new file
        os.chmod(tmp, keep)
        os.replace(tmp, path)
    except OSError as exc:
        Path(tmp).unlink(missing_ok=True)
        raise ParameterError(f"output {str(path)!r} cannot be written: {exc.strerror}") from None
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


#: Largest configuration file read [bytes]: parameter files are a few hundred bytes.
MAX_TOML_BYTES = 1 << 20


def _toml_float(text: str) -> float:
    """A TOML float, refusing one that underflows to 0 or overflows (``1e-400``, ``1e400``)
    instead of reading it silently (TOML's grammar, underscores included, is tomllib's)."""
    from ._checks import read_number

    if text.lstrip("+-") in ("inf", "nan"):
        return float(text)
    return read_number(text.replace("_", ""))


def read_toml(path, what: str = "config file") -> dict:
    """Read a small TOML file into a dict, every failure one :class:`ParameterError`.

    Parameters
    ----------
    path : str or Path
        The file (at most :data:`MAX_TOML_BYTES` bytes, UTF-8).
    what : str
        How the message names it, e.g. ``"chain file"``.

    Raises
    ------
    ParameterError
        If the name is empty, the file is missing, unreadable, too large, not UTF-8 or not
        valid TOML.
    """
    import tomllib

    text = _name(path, what, "the path of a TOML file")
    p = Path(text)
    try:
        if not p.is_file():
            raise ParameterError(f"{what} {text!r} does not exist or is not a regular file; "
                                 "allowed: the path of a TOML file")
        with p.open("rb") as fh:
            raw = fh.read(MAX_TOML_BYTES + 1)
    except OSError as exc:
        raise ParameterError(f"{what} {text!r} cannot be read: {exc.strerror}; allowed: a "
                             "TOML file this user can read") from None
    if raw.startswith(b"\xef\xbb\xbf"):  # a byte-order mark (Windows editors): not TOML's,
        raw = raw[3:]                       # and nothing in the file's text
    if len(raw) > MAX_TOML_BYTES:
        raise ParameterError(f"{what} {text!r} is larger than {MAX_TOML_BYTES} bytes; allowed: "
                             "a small TOML file of parameters")
    try:
        return tomllib.loads(raw.decode("utf-8"), parse_float=_toml_float)
    except UnicodeDecodeError:
        raise ParameterError(f"{what} {text!r} is not UTF-8 text; allowed: a TOML file") from None
    except RecursionError:
        raise ParameterError(f"{what} {text!r} nests arrays or tables too deeply; allowed: a "
                             "TOML file of parameters") from None
    except (tomllib.TOMLDecodeError, ValueError) as exc:
        why = str(exc)
        if "digits" in why:  # Python's limit on integer strings
            why = "an integer has more than 4300 digits"
        raise ParameterError(f"{what} {text!r} is not valid TOML: {why}") from None
