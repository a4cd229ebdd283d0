"""A built-in FMU older than railfmu's sources is seen as such and rebuilt before a run uses it."""
from __future__ import annotations

import shutil
import zipfile
from pathlib import Path

from railfmu.cosim.master import locate_fmu
from railfmu.fmu.build import default_source_dir, stale_reason


def _rewrite(fmu: Path, member_pattern: str, edit) -> None:
    """Rewrite the one member of ``fmu`` whose name ends with ``member_pattern`` through ``edit(text)``."""
    tmp = fmu.with_suffix(".tmp")
    with zipfile.ZipFile(fmu) as zin, zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as zout:
        hits = 0
        for info in zin.infolist():
            data = zin.read(info.filename)
            if info.filename.endswith(member_pattern):
                data, hits = edit(data.decode()).encode(), hits + 1
            zout.writestr(info, data)
    assert hits == 1
    tmp.replace(fmu)


def test_a_freshly_built_fmu_is_current(fmu_dir):
    for name in ("Bogie12", "Earthquake", "CarBody"):
        assert stale_reason(fmu_dir / f"{name}.fmu") is None


def test_changed_sources_are_seen_and_the_run_rebuilds_the_fmu(fmu_dir, tmp_path):
    d = tmp_path / "fmus"
    d.mkdir()
    fmu = d / "Earthquake.fmu"
    shutil.copy2(fmu_dir / "Earthquake.fmu", fmu)
    # as if built from other sources: its recorded hash differs from the sources' hash today
    _rewrite(fmu, "/_bundle.py", lambda t: t.replace('BUNDLE_HASH = "', 'BUNDLE_HASH = "0', 1))
    why = stale_reason(fmu)
    assert why is not None and "sources changed since it was built" in why
    # a sweep worker never rebuilds (its parent has located the FMUs)
    assert locate_fmu("Earthquake", d, build_missing=False) == fmu and stale_reason(fmu) == why
    said = []
    assert locate_fmu("Earthquake", d, log=said.append) == fmu
    assert said == [f"rebuilding Earthquake.fmu in {d}: {why}"]
    assert stale_reason(fmu) is None


def test_a_changed_slave_script_is_seen(fmu_dir, tmp_path):
    src = tmp_path / "src"
    shutil.copytree(default_source_dir(), src)
    assert stale_reason(fmu_dir / "Earthquake.fmu", source_dir=src) is None
    script = src / "Earthquake.py"
    script.write_text(script.read_text() + "\n# a maintainer's edit\n")
    assert stale_reason(fmu_dir / "Earthquake.fmu", source_dir=src) == \
        "its slave script Earthquake.py changed since it was built"


def test_an_unreadable_fmu_is_named_stale_and_a_foreign_one_is_not_judged(fmu_dir, tmp_path):
    bad = tmp_path / "Bogie12.fmu"
    bad.write_bytes(b"not a zip")
    assert "cannot be read" in stale_reason(bad)
    plain = tmp_path / "Oscillator.fmu"
    shutil.copy2(fmu_dir / "Oscillator.fmu", plain)
    _rewrite(plain, "/_bundle.py", lambda t: t.split("BUNDLE_FILES")[0])   # no file list: not built here
    assert stale_reason(plain) is None
