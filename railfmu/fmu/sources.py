"""The hash of a package's Python sources, which identifies an FMU's bundled copy of railfmu.

A module of its own so that the check of a built FMU against today's sources
(:func:`railfmu.fmu.build.stale_reason`) imports neither the adapter nor pythonfmu.
"""
from __future__ import annotations

import hashlib
from pathlib import Path
from typing import Iterable


def package_hash(pkg_dir: Path, files: Iterable[str] | None = None) -> str:
    """SHA-256 of a package's Python sources (relative paths and bytes, ``_bundle.py`` excluded): all of
    them, or only ``files`` (paths relative to ``pkg_dir``)."""
    h = hashlib.sha256()
    if files is None:
        chosen = [p for p in Path(pkg_dir).rglob("*.py") if "__pycache__" not in p.parts]
    else:
        chosen = [Path(pkg_dir) / f for f in files]
    for f in sorted(chosen):
        rel = f.relative_to(pkg_dir).as_posix()
        if rel == "_bundle.py":
            continue
        h.update(rel.encode())
        h.update(b"\0")
        h.update(f.read_bytes())
        h.update(b"\0")
    return h.hexdigest()
