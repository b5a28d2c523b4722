"""Reading a file the user named: every OSError becomes a :class:`~dotloc.errors.DataError`
that names the file and what it was meant to be."""

from __future__ import annotations

import os
from pathlib import Path

from dotloc.errors import DataError


def read_user_bytes(path: str | os.PathLike, what: str) -> bytes:
    """The bytes of ``path``, ``what`` it is (e.g. "image file") named in the error when the
    file is missing or cannot be read."""
    path = Path(path)
    try:
        return path.read_bytes()
    except FileNotFoundError:
        raise DataError(f"{what} not found: {path}") from None
    except IsADirectoryError:
        raise DataError(f"{what} {path} is a folder, not a file.") from None
    except OSError as error:
        raise DataError(f"cannot read {what} {path}: {error.strerror or error}") from None
