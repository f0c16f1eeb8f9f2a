"""Settings shared by the numba-compiled kernels of the model."""

from __future__ import annotations

import os
from pathlib import Path


def _writable(path: Path) -> bool:
    """Whether ``path`` (or its nearest existing parent) can be written to."""
    while not path.exists() and path != path.parent:
        path = path.parent
    return os.access(path, os.W_OK)


def _cache_possible() -> bool:
    """numba caches next to the sources, else in NUMBA_CACHE_DIR or the user cache
    directory, and refuses to compile a ``cache=True`` kernel when none is writable (a
    read-only install run by a service user without a home directory)."""
    if os.environ.get('NUMBA_CACHE_DIR') or _writable(Path(__file__).parent / '__pycache__'):
        return True
    try:
        return _writable(Path.home() / '.cache')
    except (KeyError, RuntimeError):  # no home directory at all
        return False


# cache the compiled kernels on disk where possible; otherwise compile them at every start
# (about 2 s) rather than fail to import
CACHE = _cache_possible()
