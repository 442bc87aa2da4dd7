"""Paths and files from the user: checked before anything is read or created (a missing
file, a folder where a file is wanted, an unwritable parent), and read without trusting
their size: a device or a pipe (``/dev/zero``) has none to check first, and a file of
gigabytes must not be read into memory to the end."""

from __future__ import annotations

import os
import re
import sys
from pathlib import Path
from typing import Any

from .errors import InvalidParameterError, ParseError

#: The largest text file prp3 reads (a fuzzy system, a preset, a sweep scenario), bytes.
MAX_TEXT_BYTES = 16 << 20

_BOM = b"\xef\xbb\xbf"


def _invalid(name: str, value: Any, allowed: str) -> InvalidParameterError:
    err = InvalidParameterError(f"invalid {name} = {value}: allowed {allowed}")
    err.parameter, err.value, err.allowed = name, str(value), allowed
    return err


def path_of(name: str, value: Any) -> Path:
    """``value`` as a Path: a str or path-like, not empty; anything else is named."""
    if isinstance(value, Path):
        return value
    if isinstance(value, (str, os.PathLike)) and str(os.fspath(value)):
        return Path(os.fspath(value))
    shown = repr(value) if isinstance(value, str) else f"a {type(value).__name__}"
    raise _invalid(name, shown, "a file path (str or os.PathLike)")


def input_file(name: str, value: Any) -> Path:
    """An existing file to read (a device or pipe passes: its size is capped on reading)."""
    p = path_of(name, value)
    if not p.exists():
        raise _invalid(name, str(p), "an existing file (it does not exist)")
    if p.is_dir():
        raise _invalid(name, str(p), "a file (this is a folder)")
    if not os.access(p, os.R_OK):
        raise _invalid(name, str(p), "a readable file (permission denied)")
    return p


def _writable_ancestor(name: str, p: Path) -> None:
    """The nearest existing ancestor of ``p`` is a folder we may create entries in."""
    probe = p.absolute().parent
    while not probe.exists():
        probe = probe.parent
    if not probe.is_dir():
        raise _invalid(name, str(p), f"a path under a folder ({probe} is a file)")
    if not os.access(probe, os.W_OK | os.X_OK):
        raise _invalid(name, str(p), f"a path under a writable folder ({probe} is not writable)")


def output_file(name: str, value: Any) -> Path:
    """A file to write: not a folder, in an existing folder we may write to."""
    p = path_of(name, value)
    if p.is_dir():
        raise _invalid(name, str(p), "a file name (this is a folder)")
    if not p.absolute().parent.is_dir():
        raise _invalid(name, str(p), f"a file in an existing folder ({p.absolute().parent} is not one)")
    _writable_ancestor(name, p)
    return p


def output_dir(name: str, value: Any) -> Path:
    """A folder to create or fill: not an existing file, under a writable folder."""
    p = path_of(name, value)
    if p.exists() and not p.is_dir():
        raise _invalid(name, str(p), "a folder (this is an existing file)")
    if p.is_dir():
        if not os.access(p, os.W_OK | os.X_OK):
            raise _invalid(name, str(p), "a writable folder (permission denied)")
    else:
        _writable_ancestor(name, p)
    return p


def read_at_most(path: Path, limit: int = MAX_TEXT_BYTES) -> bytes:
    """The first ``limit + 1`` bytes of ``path`` at most: longer than ``limit`` means the
    file is over the limit (the caller says so, naming its parameter)."""
    with path.open("rb") as f:
        return f.read(limit + 1)


def read_text(name: str, value: Any, limit: int = MAX_TEXT_BYTES, lenient: bool = False) -> tuple[Path, str]:
    """An existing UTF-8 text file of at most ``limit`` bytes, its byte-order mark
    skipped (Windows editors write one): a file that is not UTF-8 is a ParseError, or
    read with replacement characters when ``lenient`` (a Latin-1 comment in a .fis)."""
    p = input_file(name, value)
    raw = read_at_most(p, limit)
    if len(raw) > limit:
        raise _invalid(name, str(p), f"a file of at most {limit >> 20} MiB")
    raw = raw[len(_BOM) :] if raw.startswith(_BOM) else raw
    if lenient:
        return p, raw.decode("utf-8", errors="replace")
    try:
        return p, raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = raw[: exc.start].count(b"\n") + 1
        err = ParseError(f"{p}: line {line}: not UTF-8 text (byte {exc.start})")
        err.line = line
        raise err from None


def read_toml(name: str, value: Any) -> tuple[Path, dict[str, Any]]:
    """An existing TOML file (a preset, a scenario) as a dict; malformed TOML, text that
    is not UTF-8 and nesting too deep for the reader are a ParseError with the line."""
    if sys.version_info >= (3, 11):
        import tomllib
    else:  # pragma: no cover - Python 3.10
        import tomli as tomllib  # type: ignore[import-not-found, unused-ignore]
    p, body = read_text(name, value)
    try:
        return p, tomllib.loads(body)
    except tomllib.TOMLDecodeError as exc:
        found = re.search(r"line (\d+)", str(exc))
        last = body.count("\n") + 1  # "at end of document" names no line
        line, why = (int(found[1]) if found else last), str(exc)
    except RecursionError:
        # tomllib recurses once per nesting level: [[[[...]]]] a few thousand deep is enough.
        line, why = 0, "nested too deeply"
    err = ParseError(f"{p}: not valid TOML ({why})")
    err.line = line
    raise err
