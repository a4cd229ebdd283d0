"""Build the railfmu FMUs, bundling the railfmu modules they import, and validate them.

pythonfmu's builder makes the archive and the modelDescription from the slave class
(:class:`railfmu.fmu.adapter.ModelSlave`); :func:`install_native_layer` then replaces
its binaries with railfmu's own native layer for linux64, win64 and darwin64
(:mod:`railfmu.fmu.binaries`) and records the slave and the build's Python in
``resources/railfmu_native.json``.

Bundling and the ``sys.modules`` trap
-------------------------------------
Every FMU in a process shares one interpreter and one ``sys.modules``.
An FMU that bundles a package called ``railfmu`` would silently run whatever
``railfmu`` the host (or an earlier FMU) imported first. The build therefore
bundles the modules the slave imports (:func:`imported_modules`) under a name
derived from the hash of those sources,
``railfmu_b<12 hex digits>``, rewriting the package's and the FMU script's
absolute imports of ``railfmu`` accordingly (relative imports need nothing), and
names the slave module ``<FMU>_<hash>``. Two FMUs built from the same sources
share one bundled package; FMUs built from different sources, and a host that
imported any ``railfmu``, never see each other's code. The bundle also records
its hash in ``_bundle.py``; the slave compares it with the code it is actually
running and refuses to run (with a message naming both copies) on a mismatch,
which is what protects a build made with ``isolate=False``.
"""
from __future__ import annotations

import hashlib
import json
import re
import shutil
import sys
import tempfile
from pathlib import Path
from typing import Iterable

from .. import __version__
from ..errors import RailFmuError
from . import FMU_NAMES
from .sources import package_hash

PACKAGE = "railfmu"

_FROM_RE = re.compile(rf"^(\s*)from\s+{PACKAGE}(?=[\s.])", re.M)
_IMPORT_RE = re.compile(rf"^(\s*)import\s+{PACKAGE}((?:\.\w+)*)(\s+as\s+\w+)?\s*(#.*)?$", re.M)
_STRING_RE = re.compile(rf"""(["']){PACKAGE}((?:\.\w+)+)\1""")
_LEFTOVER_RE = re.compile(rf"^\s*(from\s+{PACKAGE}(?=[\s.])|import\s+(.*,\s*)?{PACKAGE}(?=[\s.,]|$)).*", re.M)


def default_source_dir() -> Path:
    """``fmu_src/`` of the source tree railfmu is imported from."""
    d = Path(__file__).resolve().parents[2] / "fmu_src"
    if not d.is_dir():
        raise RailFmuError(f"no fmu_src/ directory at {d}: building FMUs needs the railfmu source tree "
                           "(an editable install or a checkout), not an installed wheel")
    return d


def rewrite_imports(text: str, new: str, where: str = "<source>") -> str:
    """Replace absolute imports of ``railfmu`` and dotted module-path strings (``"railfmu.x.y"``) by ``new``.

    The bare string ``"railfmu"`` is left alone: it is mostly prose (messages, names).
    """
    text = _FROM_RE.sub(lambda m: f"{m.group(1)}from {new}", text)

    def _imp(m: re.Match) -> str:
        indent, dotted, alias, comment = m.group(1), m.group(2), m.group(3), m.group(4) or ""
        if alias:
            return f"{indent}import {new}{dotted}{alias}{comment}"
        if dotted:
            return f"{indent}import {new}{dotted}; import {new} as {PACKAGE}{comment}"
        return f"{indent}import {new} as {PACKAGE}{comment}"

    text = _IMPORT_RE.sub(_imp, text)
    text = _STRING_RE.sub(lambda m: f"{m.group(1)}{new}{m.group(2)}{m.group(1)}", text)
    left = _LEFTOVER_RE.search(text)
    if left:
        raise RailFmuError(f"{where}: cannot rewrite the import {left.group(0).strip()!r} for bundling; "
                           f"write it as 'from {PACKAGE}... import ...' or 'import {PACKAGE}.x as y'")
    return text


#: Subpackages bundled whole once the slave touches them: their modules import each other lazily, depending on
#: parameter choices (e.g. the scaled rig sets, a measured irregularity file), so the modules one probe run
#: imports are not all it may need.
WHOLE_SUBPACKAGES = ("models", "contact", "parameters", "track")

_PROBE = """
import json, runpy, sys
sys.path.insert(0, sys.argv[1])
ns = runpy.run_path(sys.argv[2], run_name="railfmu_bundle_probe")
inst = ns[sys.argv[3]](instance_name="probe", resources=None)
inst.to_xml()
inst.setup_experiment(0.0)
inst.enter_initialization_mode()
inst.exit_initialization_mode()
inst.do_step(0.0, 1e-3)
top = sys.argv[4]
print("FILES " + json.dumps(sorted({m.__file__ for n, m in list(sys.modules.items())
                                    if (n == top or n.startswith(top + ".")) and getattr(m, "__file__", None)})))
"""


def imported_modules(script: Path, pkg_dir: Path, class_name: str | None = None) -> list[str]:
    """The package's files (relative paths) that the slave of ``script`` imports when it is built,
    instantiated, initialised and stepped, found in a fresh interpreter; plus the whole of every
    subpackage of :data:`WHOLE_SUBPACKAGES` it touches."""
    import json as _json
    import subprocess

    script, pkg_dir = Path(script).resolve(), Path(pkg_dir).resolve()
    cls = class_name or _class_name(script.read_text(), script)
    p = subprocess.run([sys.executable, "-c", _PROBE, str(pkg_dir.parent), str(script), cls, pkg_dir.name],
                       capture_output=True, text=True)
    line = [ln for ln in p.stdout.splitlines() if ln.startswith("FILES ")]
    if p.returncode != 0 or not line:
        raise RailFmuError(f"cannot tell which {pkg_dir.name} modules {script} imports: the probe run failed:\n"
                           f"{p.stderr[-3000:]}")
    files = set()
    for f in _json.loads(line[0][6:]):
        try:
            rel = Path(f).resolve().relative_to(pkg_dir)
        except ValueError:
            continue            # a module of the same name from elsewhere: not ours to bundle
        files.add(rel.as_posix())
        if len(rel.parts) > 1 and rel.parts[0] in WHOLE_SUBPACKAGES:
            files.update(q.relative_to(pkg_dir).as_posix() for q in (pkg_dir / rel.parts[0]).rglob("*.py")
                         if "__pycache__" not in q.parts)
    for rel in list(files):     # every package on the way has its __init__
        parts = Path(rel).parts[:-1]
        for k in range(len(parts) + 1):
            init = Path(*parts[:k], "__init__.py") if k else Path("__init__.py")
            if (pkg_dir / init).is_file():
                files.add(init.as_posix())
    files.discard("_bundle.py")
    return sorted(files)


def bundle_name(digest: str) -> str:
    """The name of the package's isolated copy inside an FMU, from its source hash."""
    return f"{PACKAGE}_b{digest[:12]}"


def _isolated_slave(script: Path, name: str) -> tuple[str, str]:
    """The slave script ``script`` with its imports of the package rewritten to the bundled copy ``name``, and the
    text the FMU carries (the same behind the preamble that puts the bundle on the path)."""
    text = rewrite_imports(script.read_text(), name, str(script))
    return text, _PREAMBLE.format(name=name) + text


def stage_package(pkg_dir: Path, dest_root: Path, isolate: bool = True,
                  files: list[str] | None = None) -> tuple[str, str]:
    """Copy the package (or only ``files`` of it) into ``dest_root``, renamed when ``isolate``;
    return (bundled name, source hash)."""
    digest = package_hash(pkg_dir, files)
    name = bundle_name(digest) if isolate else PACKAGE
    dest = dest_root / name
    if files is None:
        shutil.copytree(pkg_dir, dest, ignore=shutil.ignore_patterns("__pycache__", "*.pyc", "*.egg-info"))
    else:
        for rel in files:
            (dest / rel).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(pkg_dir / rel, dest / rel)
    if isolate:
        for f in dest.rglob("*.py"):
            f.write_text(rewrite_imports(f.read_text(), name, str(f.relative_to(dest_root))))
    listed = "" if files is None else "BUNDLE_FILES = (\n" + "".join(f"    {f!r},\n" for f in files) + ")\n"
    (dest / "_bundle.py").write_text(
        f'"""Identity of this bundled copy of {PACKAGE}."""\n'
        f'BUNDLE_HASH = "{digest}"\n'
        f'ORIGINAL_NAME = "{PACKAGE}"\n'
        f'VERSION = "{__version__}"\n' + listed)
    return name, digest


_PREAMBLE = '''# --- written by railfmu.fmu.build ---------------------------------------------------------------
# The bundled package {name} may already be in sys.modules from another FMU built from the same
# sources (same hash, same content) whose resources a host may have deleted since: search this
# FMU's copy first for submodules not imported yet.
import os as _os
import sys as _sys
_here = _os.path.join(_os.path.dirname(_os.path.abspath(__file__)), "{name}")
_n = _m = None
for _n, _m in list(_sys.modules.items()):
    if (_n == "{name}" or _n.startswith("{name}.")) and isinstance(getattr(_m, "__path__", None), list):
        _d = _os.path.join(_here, *_n.split(".")[1:])
        if _d not in _m.__path__:
            _m.__path__.insert(0, _d)
del _n, _m
# -------------------------------------------------------------------------------------------------
'''

NATIVE_CONFIG = "resources/railfmu_native.json"


def _bytecode(name: str, source: bytes) -> tuple[str, bytes]:
    """The archive name and bytes of the compiled form of the module source ``name`` for this Python.

    A hash-checked ``.pyc`` (PEP 552): Python uses it only while the source's hash matches, whatever the
    files' times (an FMU's files get the time of their extraction), so a fresh extraction imports its
    modules without compiling them (benchmarks/profile_start.py: 68 ms of a fresh process's first run of
    Bogie12 and TrackCurvature). Another Python version looks for its own file name and compiles the sources
    as before."""
    import importlib.util
    import marshal

    # the plain (not -O) form, named as a normal import looks for it: not by importlib's cache_from_source,
    # which follows the build's own PYTHONPYCACHEPREFIX and -O
    code = compile(source, name, "exec", dont_inherit=True, optimize=0)
    flags = 0b11                              # hash-based, checked against the source
    data = (importlib.util.MAGIC_NUMBER + flags.to_bytes(4, "little") + importlib.util.source_hash(source)
            + marshal.dumps(code))
    folder, _, file = name.rpartition("/")
    return f"{folder}/__pycache__/{file[:-3]}.{sys.implementation.cache_tag}.pyc", data


def install_native_layer(fmu: Path, module: str, class_name: str) -> None:
    """Replace the binaries pythonfmu put in ``fmu`` by railfmu's own native layer (all platforms), record
    the slave and the build's Python in ``resources/railfmu_native.json`` and add the modules' bytecode for
    the build's Python (:func:`_bytecode`)."""
    import zipfile
    from xml.etree import ElementTree

    from .binaries import PLATFORMS, native_libraries, python_record

    libs = native_libraries()
    with zipfile.ZipFile(fmu) as z:
        items = [(i, z.read(i.filename)) for i in z.infolist()
                 if not i.filename.startswith("binaries/") and i.filename != NATIVE_CONFIG]
        md = ElementTree.fromstring(z.read("modelDescription.xml"))
    ident = md.find("CoSimulation").get("modelIdentifier")
    config = {"format": 1, "module": module, "class": class_name, "guid": md.get("guid"), "python": python_record()}
    tmp = fmu.with_suffix(".fmu.tmp")
    with zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as z:
        for info, data in items:
            z.writestr(info, data)
        for info, data in items:
            if info.filename.startswith("resources/") and info.filename.endswith(".py") and \
                    sys.implementation.cache_tag:
                z.writestr(*_bytecode(info.filename, data))
        for platform, lib in libs.items():
            z.write(lib, f"binaries/{platform}/{ident}{PLATFORMS[platform][1]}")
        z.writestr(NATIVE_CONFIG, json.dumps(config, indent=1, ensure_ascii=False))
    tmp.replace(fmu)


def build_fmu(script: str | Path, out_dir: str | Path, *, package_dir: str | Path | None = None,
              isolate: bool = True) -> Path:
    """Build one FMU from a thin slave script (``fmu_src/<Name>.py`` with ``class <Name>(ModelSlave)``).

    Parameters
    ----------
    script : path
        The slave script; the FMU and its modelIdentifier take the class name.
    out_dir : path
        Directory of the ``.fmu`` (created if missing).
    package_dir : path, optional
        The package to bundle; default the ``railfmu`` being run.
    isolate : bool
        Bundle under a hash-derived name (default). With False the package is
        bundled as ``railfmu`` and the FMU refuses to run if the host has another copy.
    """
    from pythonfmu.builder import FmuBuilder

    script = Path(script).resolve()
    if not script.is_file():
        raise RailFmuError(f"FMU source {script} does not exist")
    pkg_dir = Path(package_dir).resolve() if package_dir else Path(__file__).resolve().parents[1]
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix="railfmu_stage_") as td:
        stage = Path(td)
        name, digest = stage_package(pkg_dir, stage, isolate, imported_modules(script, pkg_dir))
        text, carried = _isolated_slave(script, name) if isolate else (script.read_text(),) * 2
        # a slave module name of its own per build, so that two builds of one FMU never share a module
        module = f"{script.stem}_{hashlib.sha256((digest + text).encode()).hexdigest()[:10]}"
        staged = stage / f"{module}.py"
        staged.write_text(carried)
        before_path = list(sys.path)
        before_mods = set(sys.modules)
        try:
            fmu = FmuBuilder.build_FMU(staged, dest=out, project_files=[stage / name],
                                       canGetAndSetFMUstate=True, canSerializeFMUstate=True)
        except RailFmuError:
            raise
        except Exception as e:
            raise RailFmuError(f"building the FMU from {script} failed: {type(e).__name__}: {e}") from e
        finally:
            sys.path[:] = before_path
            for m in set(sys.modules) - before_mods:
                if m == module or (name != PACKAGE and (m == name or m.startswith(name + "."))):
                    del sys.modules[m]
        install_native_layer(Path(fmu), module, _class_name(text, script))
    return Path(fmu)


def _class_name(text: str, script: Path) -> str:
    """The slave class of a slave script: the class named like the script (pythonfmu's convention)."""
    names = re.findall(r"^class\s+(\w+)\s*\(", text, re.M)
    if script.stem in names:
        return script.stem
    if len(names) == 1:
        return names[0]
    raise RailFmuError(f"{script}: cannot tell the slave class among {names}; name it like the file ({script.stem})")


def build_all(out_dir: str | Path = "build/fmus", names: Iterable[str] | None = None, *,
              source_dir: str | Path | None = None) -> list[Path]:
    """Build the railfmu FMUs (default all of :data:`FMU_NAMES`) into ``out_dir``; return their paths."""
    src = Path(source_dir) if source_dir else default_source_dir()
    wanted = list(names) if names else list(FMU_NAMES)
    unknown = [n for n in wanted if not (src / f"{n}.py").is_file()]
    if unknown:
        have = sorted(p.stem for p in src.glob("*.py") if not p.stem.startswith("_"))
        raise RailFmuError(f"no FMU source for {', '.join(unknown)} in {src}; available: {', '.join(have)}")
    return [build_fmu(src / f"{n}.py", out_dir) for n in wanted]


def validate_all(fmu_dir: str | Path) -> dict[str, list[str]]:
    """fmpy's ``validate_fmu`` on every ``.fmu`` in ``fmu_dir``: ``{FMU name: [problems]}``."""
    from fmpy.validation import validate_fmu

    out: dict[str, list[str]] = {}
    for p in sorted(Path(fmu_dir).glob("*.fmu")):
        try:
            out[p.stem] = [str(x) for x in validate_fmu(str(p))]
        except Exception as e:  # noqa: BLE001 - a broken archive is a problem to report, not a crash
            out[p.stem] = [f"cannot be read: {type(e).__name__}: {e}"]
    return out


def stale_reason(fmu: str | Path, source_dir: str | Path | None = None) -> str | None:
    """Why the built-in FMU ``fmu`` no longer matches the sources it would be built from today, or None.

    The bundle records its files and their hash (``_bundle.py``); the FMU is stale when one of those files
    changed or is gone, or when its slave script (``fmu_src/<Name>.py``) changed. An FMU without such a
    record (not built by :func:`build_fmu`, or built without isolation) is not judged: None. The native
    layer is not compared (its binaries are built from the C source by hash, see :mod:`.binaries`)."""
    import ast
    import zipfile

    fmu = Path(fmu)
    pkg_dir = Path(__file__).resolve().parents[1]
    script = Path(source_dir or default_source_dir()) / f"{fmu.stem}.py"
    try:
        with zipfile.ZipFile(fmu) as z:
            names = z.namelist()
            bundle = next((n for n in names if re.fullmatch(rf"resources/{PACKAGE}_b[0-9a-f]{{12}}/_bundle\.py", n)),
                          None)
            if bundle is None:
                return None
            record = {t.targets[0].id: ast.literal_eval(t.value) for t in ast.parse(z.read(bundle).decode()).body
                      if isinstance(t, ast.Assign) and isinstance(t.targets[0], ast.Name)}
            config = json.loads(z.read(NATIVE_CONFIG)) if NATIVE_CONFIG in names else {}
            slave = z.read(f"resources/{config['module']}.py").decode() if config.get("module") else None
    except (OSError, zipfile.BadZipFile, KeyError, ValueError, SyntaxError) as e:
        return f"its bundle cannot be read ({type(e).__name__}: {e})"
    files = record.get("BUNDLE_FILES")
    if files is None or "BUNDLE_HASH" not in record:
        return None
    gone = [f for f in files if not (pkg_dir / f).is_file()]
    if gone:
        return f"{PACKAGE}/{gone[0]} it bundles is gone"
    digest = package_hash(pkg_dir, files)
    if digest != record["BUNDLE_HASH"]:
        return f"{PACKAGE}'s sources changed since it was built (bundle {record['BUNDLE_HASH'][:12]}, now {digest[:12]})"
    if slave is not None and script.is_file() and slave != _isolated_slave(script, bundle_name(digest))[1]:
        return f"its slave script {script.name} changed since it was built"
    return None
