"""Compilation glue: one source for the compiled and the plain-Python physics.

The wheel-rail primitives (:mod:`railfmu.contact`) and the models' right-hand
sides (:mod:`railfmu.models`) are written once, as plain float code on scalars,
small arrays and parameter records. :func:`kernel` compiles such a function with
numba when numba is importable (and not switched off); :func:`python` gives the
same function as plain Python, with every kernel it calls replaced by its own
plain-Python twin, so that the Python path runs exactly the compiled source.

Parameter records
-----------------
A kernel reads its parameters by name from a record ``p`` (``p.r0``, ``p.lam``).
:class:`RecordType` defines one: its ``pack`` gives a one-row NumPy structured
array for the compiled path (numba passes it as one pointer, about 0.4 us a call;
a NamedTuple of 30 floats costs 3 us to unbox) and its ``row`` a NamedTuple for
the Python path (plain attribute reads on floats). Kernels take the one-row
container and read ``prm[0]``.

Switches and caching
--------------------
* ``RAILFMU_JIT=0`` in the environment disables the compilation (pure Python).
* Compiled code is cached on disk (numba ``cache=True``). An FMU runs the railfmu
  sources from a fresh extraction directory every time it is loaded, where
  numba's default cache (keyed by file path and modification time) never hits.
  For the numba versions in :data:`TESTED_NUMBA`, a cache locator keys the cache
  by the package name and the SHA-256 of the physics sources (this file,
  ``units.py``, ``contact/`` and ``models/``: a kernel inlines the kernels it
  calls, so a change in any of them must miss) under ``$RAILFMU_CACHE_DIR``
  (default ``~/.cache/railfmu/numba``). The locator uses numba's internal cache
  classes (``_CacheLocator``, ``_CacheImpl._locator_classes``), which have no
  public equivalent; on any other numba version, or if they moved, numba's own
  locators are kept: the kernels still run and are cached where numba caches,
  and a fresh FMU extraction only pays the compilation again.
"""
from __future__ import annotations

import hashlib
import os
import types
from pathlib import Path
from typing import Any, Callable, NamedTuple, Sequence

import numpy as np

from .switches import env_switch

_ENV_SWITCH = "RAILFMU_JIT"
_ENV_CACHE = "RAILFMU_CACHE_DIR"
#: numba versions (major.minor) whose internal cache API the source-hash locator was tested with.
TESTED_NUMBA: tuple[str, ...] = ("0.68",)
#: Package folders and files whose sources key the kernel cache.
_HASHED = ("jit.py", "units.py", "contact", "models")
_PKG_DIR = Path(__file__).resolve().parent


def _switched_off() -> bool:
    return not env_switch(_ENV_SWITCH, True)


def _full_cache_load() -> bool:
    """``RAILFMU_FULL_CACHE_LOAD`` on: numba's own load of cached kernels."""
    return env_switch("RAILFMU_FULL_CACHE_LOAD", False)


def _numba():
    """(the numba module or None if it is missing, disabled or broken; why it is None)."""
    if _switched_off():
        return None, f"switched off ({_ENV_SWITCH}={os.environ.get(_ENV_SWITCH)})"
    try:
        import numba
    except Exception as e:  # noqa: BLE001 - any import failure means: no JIT
        return None, f"numba cannot be imported in this Python ({type(e).__name__}: {e})"
    return numba, ""


_NB, _NB_WHY = _numba()
#: True when :func:`kernel` compiles (numba present and not disabled by ``RAILFMU_JIT=0``).
AVAILABLE = _NB is not None


def status() -> tuple[str, bool]:
    """Whether the kernels are compiled here, in words, and whether that is a fault to warn about.

    Switched off by ``RAILFMU_JIT=0`` is a choice, not a fault; numba missing or broken is one.
    """
    if _NB is not None:
        return f"compiled (numba {_NB.__version__})", False
    if _switched_off():
        return f"pure Python, {_NB_WHY}", False
    return f"pure Python, about 15 times slower: {_NB_WHY}", True


def physics_source_hash() -> str:
    """SHA-256 (hex, 20 digits) of the sources the compiled kernels are made of."""
    h = hashlib.sha256()
    for name in _HASHED:
        p = _PKG_DIR / name
        # an FMU's bundle holds only the subpackages its model needs (the car body no contact/)
        files = sorted(p.glob("*.py")) if p.is_dir() else [p] if p.is_file() else []
        for f in files:
            h.update(f.relative_to(_PKG_DIR).as_posix().encode())
            h.update(f.read_bytes())
    return h.hexdigest()[:20]


def install_hash_locator(nb) -> bool:
    """Make numba cache railfmu's kernels by source hash (see the module docstring)."""
    if ".".join(nb.__version__.split(".")[:2]) not in TESTED_NUMBA:
        return False
    try:
        from numba.core import caching
        base_cls = caching._CacheLocator
        impl = getattr(caching, "CacheImpl", None) or getattr(caching, "_CacheImpl")
        classes = impl._locator_classes
    except Exception:  # noqa: BLE001 - internal API moved: keep numba's own locators
        return False
    pkg = str(_PKG_DIR) + os.sep
    src_hash = physics_source_hash()

    class _SourceHashLocator(base_cls):
        def __init__(self, py_func, py_file):
            self._py_file = py_file
            self._hash = src_hash
            root = os.environ.get(_ENV_CACHE) or os.path.join(Path.home(), ".cache", "railfmu", "numba")
            # one directory per source version and package name: a cached kernel refers to its module by
            # name, so an FMU's bundled copy (railfmu_b<hash>) never loads code written by another copy
            self._cache_path = os.path.join(root, f"{__name__.rpartition('.')[0]}-{self._hash}")

        def ensure_cache_path(self):
            os.makedirs(self._cache_path, exist_ok=True)
            import tempfile
            tempfile.TemporaryFile(dir=self._cache_path).close()

        def get_cache_path(self):
            return self._cache_path

        def get_source_stamp(self):
            return self._hash

        def get_disambiguator(self):
            return self._hash[:10]

        @classmethod
        def from_function(cls, py_func, py_file):
            if not os.path.abspath(py_file).startswith(pkg):
                return None
            try:
                inst = cls(py_func, py_file)
                inst.ensure_cache_path()
            except OSError:
                return None
            return inst

    try:
        if not any(getattr(c, "_railfmu_pkg", "") == pkg for c in classes):
            _SourceHashLocator._railfmu_pkg = pkg
            classes.insert(0, _SourceHashLocator)
        return True
    except Exception:  # noqa: BLE001
        return False


#: True when the source-hash cache locator is in use (else numba's own cache locators).
HASH_LOCATOR = install_hash_locator(_NB) if _NB is not None else False


def install_lean_cache_load(nb) -> bool:
    """Load railfmu's cached kernels without numba's compiler set-up (0.13-0.16 s of a process's start,
    benchmarks/README.md).

    Before it loads a cached function numba refreshes its target context: it imports and registers every
    implementation it could compile (``numba.np``, ``numba.cpython``, ``numba.typed``, ...), which a
    compiled function loaded from the cache does not use. What loaded code does need is what that refresh
    adds to LLVM's symbol table: the NRT (the runtime that arrays made inside a kernel need) and the hash
    secrets of ``numba.cpython.hashing``; the rest of the table (numba's C helpers, the math functions)
    comes with the target context itself. For the caches of :func:`install_hash_locator` (and only those)
    the load then does exactly that and nothing more; a cache miss compiles as always, and the compiler
    refreshes the context itself. Uses numba's internal ``Cache.load_overload``, for the numba versions in
    :data:`TESTED_NUMBA` only: on others (or if it moved) numba's own load is kept.
    """
    if ".".join(nb.__version__.split(".")[:2]) not in TESTED_NUMBA:
        return False
    try:
        from numba.core import caching
        cache_cls = caching.Cache
        numba_load = cache_cls.load_overload
        cache_cls._load_overload, cache_cls._guard_against_spurious_io_errors   # noqa: B018 - both must exist
    except Exception:  # noqa: BLE001 - internal API moved: keep numba's own load
        return False
    if getattr(numba_load, "_railfmu_lean", False):
        return True              # installed by another copy of the package in this process

    ready: list = []

    def load_overload(self, sig, target_context):
        locator = getattr(getattr(self, "_impl", None), "locator", None)
        if not getattr(locator, "_railfmu_pkg", ""):
            return numba_load(self, sig, target_context)
        if not ready:
            from numba.core.runtime import rtsys
            import numba.cpython.hashing  # noqa: F401 - registers the hash secrets' symbols
            rtsys.initialize(target_context)
            ready.append(True)
        with self._guard_against_spurious_io_errors():
            return self._load_overload(sig, target_context)

    load_overload._railfmu_lean = True
    load_overload.__doc__ = numba_load.__doc__
    cache_cls.load_overload = load_overload
    return True


#: True when railfmu's cached kernels load without numba's compiler set-up (:func:`install_lean_cache_load`).
LEAN_CACHE_LOAD = install_lean_cache_load(_NB) if HASH_LOCATOR and not _full_cache_load() else False


_PYTHON_FORM: dict[int, Callable] = {}


def kernel(f: Callable | None = None, *, python_form: Callable | None = None, inline: bool = False):
    """Compile ``f`` with numba (cached, no GIL, NumPy error model), or return it unchanged.

    ``python_form`` (keyword, for ``@kernel(python_form=g)``) is an equivalent NumPy formulation of a
    piece of linear algebra that the Python path runs instead of ``f``'s element loops (which are
    what numba compiles well and plain Python runs slowly); the two may differ only in the
    summation order. Without numba, ``g`` is what the name is bound to.

    ``inline=True`` makes numba inline ``f``'s code into the kernels that call it (``inline="always"``)
    instead of calling it: the same arithmetic, without the call (whose arguments, each array a struct of
    several words, go through memory); for a kernel called from few places in a hot loop.
    """
    if f is None:
        return lambda fn: kernel(fn, python_form=python_form, inline=inline)
    if _NB is None:
        return python_form or f
    d = _NB.njit(cache=True, nogil=True, error_model="numpy", inline="always" if inline else "never")(f)
    if python_form is not None:
        _PYTHON_FORM[id(d)] = python_form
    return d


def specialise(template: Callable, name: str, compile: bool = True, **bindings: Callable) -> Callable:
    """A kernel made of ``template``'s code with some of its global names bound to other kernels.

    Used for code that is the same for several models except for the functions it calls (the RK4
    loop around a right-hand side). ``name`` becomes the function's qualified name, which keys
    numba's cache file, so that two specialisations never share a cache entry. ``compile=False``
    gives the plain function (for a caller that compiles it otherwise, e.g. as a C callback).
    """
    fn = getattr(template, "py_func", template)
    g = dict(fn.__globals__)
    g.update(bindings)
    out = types.FunctionType(fn.__code__, g, name, fn.__defaults__, fn.__closure__)
    out.__qualname__ = name
    out.__module__ = fn.__module__
    out.__doc__ = fn.__doc__
    return kernel(out) if compile else out


_TWINS: dict[int, Callable] = {}


def python(f: Callable) -> Callable:
    """The plain-Python twin of kernel ``f``: its source, calling the Python twins of the kernels it uses.

    Without numba ``f`` is returned as it is (it already is plain Python). A kernel declared with a
    ``python_form`` gives that form. The twin sees its module's globals as they are when it is made
    (a copy, with the kernels replaced): make twins after the module has defined what they call.
    """
    py = getattr(f, "py_func", None)
    if py is None:
        return f
    key = id(f)
    if key in _PYTHON_FORM:
        return _PYTHON_FORM[key]
    twin = _TWINS.get(key)
    if twin is not None:
        return twin
    g = dict(py.__globals__)
    twin = types.FunctionType(py.__code__, g, py.__name__, py.__defaults__, py.__closure__)
    twin.__qualname__ = py.__qualname__
    twin.__doc__ = py.__doc__
    _TWINS[key] = twin
    for k, v in py.__globals__.items():
        if hasattr(v, "py_func") and hasattr(v, "signatures"):
            g[k] = python(v)
    return twin


class RecordType:
    """A named record of parameters: a NamedTuple for Python and a structured dtype for numba.

    Parameters
    ----------
    name : str
        Name of the NamedTuple class.
    fields : sequence of (str, type)
        Field names and types, in order: ``float``, ``int``, or ``(float, n)`` / ``(int, n)`` for a table of
        ``n`` floats or of ``n`` indices (a tuple in the NamedTuple, a nested array in the dtype: a kernel reads
        ``p.name[i]``). An index table is unsigned in the dtype, so that indexing with its entries needs no
        wraparound of negative indices in compiled code.
    """

    def __init__(self, name: str, fields: Sequence[tuple[str, Any]]):
        self.names = tuple(n for n, _ in fields)
        self._sizes = {n: t for n, t in fields if isinstance(t, tuple)}
        self.row_type = NamedTuple(name, [(n, tuple if isinstance(t, tuple) else t) for n, t in fields])
        self.dtype = np.dtype([(n, np.float64 if t[0] is float else np.uint64, (t[1],)) if isinstance(t, tuple) else
                               (n, np.float64 if t is float else np.int64) for n, t in fields])

    def _value(self, n: str, t: type, v: Any):
        if n not in self._sizes:
            return float(v) if t is float else int(v)
        kind, size = self._sizes[n]
        vals = tuple(kind(x) for x in v)
        if len(vals) > size:
            raise ValueError(f"record {self.row_type.__name__}: table {n} has {len(vals)} entries, room for {size}")
        return vals + (kind(0),) * (size - len(vals))

    def row(self, values: dict[str, Any]) -> tuple:
        """The NamedTuple of ``values`` (every field given once; unknown or missing names raise).

        A table field takes any sequence of at most its size of floats (or integers), padded with zeros."""
        missing = [n for n in self.names if n not in values]
        extra = [n for n in values if n not in self.names]
        if missing or extra:
            raise KeyError(f"record {self.row_type.__name__}: missing {missing}, unknown {extra}")
        types_ = self.row_type.__annotations__
        return self.row_type(**{n: self._value(n, types_[n], values[n]) for n in self.names})

    def pack(self, row: tuple) -> np.ndarray:
        """A one-row structured array holding ``row`` (the compiled path's container)."""
        a = np.zeros(1, dtype=self.dtype)
        for n in self.names:
            a[0][n] = getattr(row, n)
        return a


__all__ = ["AVAILABLE", "HASH_LOCATOR", "LEAN_CACHE_LOAD", "TESTED_NUMBA", "RecordType", "install_hash_locator",
           "install_lean_cache_load", "kernel", "physics_source_hash", "python", "specialise"]
