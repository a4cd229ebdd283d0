"""The params subcommand and the CLI frame."""
import json
import subprocess
import sys

import pytest

from railfmu.cli import main


def test_params_show_prints_table_with_units_and_sources(capsys):
    assert main(["params", "show", "cheng2012"]) == 0
    out = capsys.readouterr().out
    assert "name" in out and "unit" in out and "range" in out and "source" in out
    line = next(ln for ln in out.splitlines() if ln.startswith("K_px "))
    assert "900000" in line and "N/m" in line and "Cheng 2012, Table I" in line
    assert "assumption:" in next(ln for ln in out.splitlines() if ln.startswith("C_py "))


def test_params_list_and_json(capsys):
    assert main(["params", "list"]) == 0
    out = capsys.readouterr().out
    for n in ("cheng2012", "anyakwo2012_full", "anyakwo2012_rig"):
        assert n in out
    assert main(["params", "show", "anyakwo2012_rig", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["derived_from"] == "anyakwo2012_full"
    assert {f["name"]: f["unit"] for f in d["fields"]}["K_py"] == "N/m"


@pytest.mark.parametrize("argv, msg", [
    (["params", "show", "chen"], "railfmu: error: unknown parameter set 'chen' (did you mean 'cheng2012'?)"),
    (["params", "show", "cheng2012", "--set", "mu=nan"], "parameter 'mu' = nan is not finite"),
    (["params", "show", "cheng2012", "--set", "mu"], "--set 'mu': write NAME=VALUE"),
])
def test_params_errors_are_one_line_with_exit_2(capsys, argv, msg):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert msg in err and "Traceback" not in err


@pytest.mark.parametrize("cmd", ["params", "build", "validate", "run", "sweep", "critical-speed", "plot",
                                 "export-ssp"])
def test_every_subcommand_has_help(cmd):
    r = subprocess.run([sys.executable, "-m", "railfmu", cmd, "--help"], capture_output=True, text=True)
    assert r.returncode == 0 and "usage: railfmu " + cmd in r.stdout
