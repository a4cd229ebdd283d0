"""An FMU bundles (and hashes) only the railfmu modules its slave imports."""
from __future__ import annotations

import shutil
import zipfile
from pathlib import Path

import railfmu
from railfmu.fmu.build import build_fmu, default_source_dir, imported_modules

SRC = default_source_dir()
NOT_BUNDLED = ("cli.py", "__main__.py", "cosim/", "analysis/", "fmu/build.py", "fmu/docs.py", "fmu/binaries.py")


def _bundled(fmu: Path) -> tuple[str, list[str]]:
    with zipfile.ZipFile(fmu) as z:
        names = [n for n in z.namelist() if n.startswith("resources/railfmu_b") and n.endswith(".py")]
    top = names[0].split("/")[1]
    return top, sorted(n.split("/", 2)[2] for n in names)


def test_the_bundle_lists_what_the_slave_imports_and_nothing_of_the_tools(fmu_dir, fmu_names):
    for name in fmu_names:
        top, files = _bundled(fmu_dir / f"{name}.fmu")
        assert {"__init__.py", "_bundle.py", "fmu/adapter.py", "fmu/spec.py", "fmu/xml.py", "units.py",
                "models/base.py"} <= set(files), (name, files)
        bad = [f for f in files if f.startswith(NOT_BUNDLED)]
        assert not bad, (name, bad)
        pkg = Path(railfmu.__file__).parent
        assert sorted(files) == sorted(imported_modules(SRC / f"{name}.py", pkg) + ["_bundle.py"])


def test_an_edit_outside_the_bundle_keeps_its_name_and_one_inside_changes_it(tmp_path):
    pkg = Path(railfmu.__file__).parent
    copy = tmp_path / "src" / "railfmu"
    shutil.copytree(pkg, copy, ignore=shutil.ignore_patterns("__pycache__"))
    a = build_fmu(SRC / "TrackCurvature.py", tmp_path / "a", package_dir=copy)
    analysis = copy / "analysis" / "__init__.py"
    analysis.write_text('"""An edited docstring."""\n' + analysis.read_text())
    b = build_fmu(SRC / "TrackCurvature.py", tmp_path / "b", package_dir=copy)
    assert _bundled(a)[0] == _bundled(b)[0]
    units = copy / "units.py"
    units.write_text(units.read_text() + "\n# an edit inside the bundle\n")
    c = build_fmu(SRC / "TrackCurvature.py", tmp_path / "c", package_dir=copy)
    assert _bundled(c)[0] != _bundled(a)[0]


_IMPORT_SCRIPT = """
import importlib, importlib.machinery, json, sys
compiled = []
real = importlib.machinery.SourceFileLoader.source_to_code
def source_to_code(self, data, path, *a, **k):
    compiled.append(path)
    return real(self, data, path, *a, **k)
importlib.machinery.SourceFileLoader.source_to_code = source_to_code
sys.dont_write_bytecode = True
sys.path.insert(0, sys.argv[1])
mod = importlib.import_module(sys.argv[2])
print(json.dumps([p for p in compiled if p.startswith(sys.argv[1])]))
"""


def test_the_fmu_carries_hash_checked_bytecode_that_a_fresh_extraction_uses_and_an_edit_overrides(fmu_dir, tmp_path):
    """Every module of the bundle comes with its .pyc for the build's Python (PEP 552, checked hash): the
    slave module imports from a fresh extraction compiling nothing; a source edited after the build is
    compiled from its text, even with its size and time as before."""
    import json
    import os
    import subprocess
    import sys

    fmu = fmu_dir / "TrackCurvature.fmu"
    with zipfile.ZipFile(fmu) as z:
        names = z.namelist()
        z.extractall(tmp_path)
    sources = [n for n in names if n.startswith("resources/") and n.endswith(".py")]
    assert sources
    for n in sources:
        folder, _, file = n.rpartition("/")
        pyc = f"{folder}/__pycache__/{file[:-3]}.{sys.implementation.cache_tag}.pyc"
        assert pyc in names, n
        flags = int.from_bytes((tmp_path / pyc).read_bytes()[4:8], "little")
        assert flags == 0b11, (pyc, flags)       # hash-based, checked against the source
    res = tmp_path / "resources"
    module = json.loads((res / "railfmu_native.json").read_text())["module"]

    def compiled() -> list[str]:
        out = subprocess.run([sys.executable, "-c", _IMPORT_SCRIPT, str(res), module], capture_output=True,
                             text=True, timeout=300)
        assert out.returncode == 0, out.stderr
        return [Path(p).relative_to(res).as_posix() for p in json.loads(out.stdout.strip().splitlines()[-1])]

    assert compiled() == []
    units = next(res.glob("railfmu_b*/units.py"))
    before = units.stat()
    text = units.read_text()
    assert "9.81" in text
    units.write_text(text.replace("9.81", "9.82", 1))        # same size
    os.utime(units, ns=(before.st_atime_ns, before.st_mtime_ns))  # and time: only the hash tells
    assert compiled() == [units.relative_to(res).as_posix()]


_UNPACK_SCRIPT = """
import importlib, json, sys
from pathlib import Path
from railfmu.cosim.master import _unpack
fmu, out = Path(sys.argv[1]), Path(sys.argv[2])
first = Path(_unpack("a", fmu, out / "1"))
module = json.loads((first / "resources" / "railfmu_native.json").read_text())["module"]
sys.path.insert(0, str(first / "resources"))
importlib.import_module(module)
second = Path(_unpack("b", fmu, out / "2"))
count = lambda d: sum(1 for p in d.rglob("*.pyc"))
print(count(first), count(second), (second / "resources" / (module + ".py")).is_file())
"""


def test_a_process_that_imported_an_fmus_slave_unpacks_it_again_without_the_bytecode(fmu_dir, tmp_path):
    import subprocess
    import sys
    out = subprocess.run([sys.executable, "-c", _UNPACK_SCRIPT, str(fmu_dir / "Earthquake.fmu"), str(tmp_path)],
                         capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    first, second, source = out.stdout.split()
    assert int(first) > 10 and int(second) == 0 and source == "True"
