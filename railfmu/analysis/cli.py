"""``railfmu critical-speed``: critical speeds of the two models as a table or JSON."""
from __future__ import annotations

import argparse
import json
import math
import sys

from ..errors import RailFmuError

_DEFS = {"linear": ("linear",), "nonlinear": ("nonlinear",), "both": ("linear", "nonlinear"),
         "linear_saturated": ("linear_saturated",), "ramp_down": ("nonlinear_ramp_down",)}


def _overrides(items) -> dict[str, str]:
    from ..cli import parse_overrides
    return parse_overrides(items)


#: The speeds the 12-DOF bogie's linear critical speed is searched between by default [m/s].
BOGIE12_RANGE = (30.0, 250.0)


def bogie12_rows(params_name: str | None, overrides: dict, definitions: tuple[str, ...],
                 v_range: tuple[float, float] = BOGIE12_RANGE) -> list[dict]:
    """Linear critical speed of the 12-DOF bogie on tangent track (G0, the centred state)."""
    from ..models.bogie12 import Bogie12
    from ..parameters import get_parameter_set
    from ..units import to_kmh
    from . import stability as st

    if any(d != "linear" for d in definitions):
        raise RailFmuError("for --model bogie12 only --definition linear is available (eigenvalues on tangent "
                           "track); the nonlinear behaviour on the curve is in the Figs. 4-5 sweeps")
    ps = get_parameter_set(params_name or Bogie12.default_parameter_set).with_overrides(overrides)
    m = Bogie12(ps, geometry="G0")
    cs = st.linear_critical_speed(m, v_range[0], v_range[1], 1e-3, inputs={"curvature": 0.0, "cant": 0.0})
    return [{"case": f"{ps.name}, tangent track", "parameter_set": ps.name, "definition": "linear",
             "V_cr_m_s": cs.V, "V_cr_km_h": to_kmh(cs.V), "frequency_Hz": cs.frequency,
             "wavelength_m": cs.wavelength, "tolerance_m_s": 1e-3, "options": "geometry G0, centred state",
             "parameters": {k: ps[k] for k in ("K_px", "K_py", "C_sx", "C_sy", "lam", "mu")}, "paper_m_s": None}]


def vehicle_rows(params_name: str | None, overrides: dict, definitions: tuple[str, ...],
                 carbody: str | None = None, v_range: tuple[float, float] = BOGIE12_RANGE) -> list[dict]:
    """Linear critical speed of the whole vehicle (a car body on two bogies, tangent track, G0) beside the bogie
    alone, and the car body's modes at the critical speed."""
    from ..models.carbody import CarBody
    from ..models.vehicle import Vehicle
    from ..parameters import get_parameter_set
    from ..units import to_kmh
    from .vehicle_modes import mode_table, vehicle_critical_speed, vehicle_modes

    if any(d != "linear" for d in definitions):
        raise RailFmuError("for --model vehicle only --definition linear is available (eigenvalues on tangent track)")
    ps = get_parameter_set(params_name or Vehicle.default_parameter_set).with_overrides(overrides)
    if ps.name == "cooperrider":
        # DYTSI's car runs as DYTSI runs it: its car body, its contact table and its creep law
        from .cooperrider import OPTIONS
        from ..contact.external_table import DYTSI_TABLE
        cb = get_parameter_set(carbody or "carbody_cooperrider")
        v = Vehicle(ps, cb, contact_table_file=str(DYTSI_TABLE), **OPTIONS)
        options, rows = "geometry table_file (DYTSI RSGEO.dat), saturation she, centred state", []
    else:
        cb = get_parameter_set(carbody or CarBody.default_parameter_set)
        v = Vehicle(ps, cb, geometry="G0")
        options = "geometry G0, centred state"
        rows = bogie12_rows(ps.name, overrides, definitions, v_range)
        rows[0]["case"] = f"{ps.name} bogie alone, tangent track"
    cs = vehicle_critical_speed(v, v_range[0], v_range[1])
    rows.append({"case": f"{ps.name} under {cb.name}, tangent track", "parameter_set": ps.name, "carbody": cb.name,
                 "definition": "linear", "V_cr_m_s": cs.V, "V_cr_km_h": to_kmh(cs.V), "frequency_Hz": cs.frequency,
                 "wavelength_m": cs.wavelength, "tolerance_m_s": 1e-3, "options": options,
                 "modes_at_V_cr": mode_table(vehicle_modes(v, cs.V)), "paper_m_s": None})
    return rows


def roller_rig_rows(params_name: str | None, overrides: dict, definitions: tuple[str, ...],
                    progress=None, v_range: tuple[float, float] | None = None) -> list[dict]:
    from ..parameters import get_parameter_set
    from .anyakwo_study import critical_speed_table

    if params_name is None and not overrides:
        if v_range is not None:
            raise RailFmuError("--v-lo and --v-hi apply to one parameter set: the standard table's full-scale and "
                               "1/5 cases need different speeds; add --params (e.g. --params anyakwo2012_full)")
        return critical_speed_table(definitions=definitions, progress=progress)
    ps = get_parameter_set(params_name or "anyakwo2012_full").with_overrides(overrides)
    return critical_speed_table(definitions=definitions, params=ps, progress=progress, v_range=v_range)


def _speed_range(args: argparse.Namespace, default: tuple[float, float] | None) -> tuple[float, float] | None:
    """The search interval --v-lo/--v-hi [m/s] (either may be left at the default), checked."""
    if args.v_lo is None and args.v_hi is None:
        return default
    lo = args.v_lo if args.v_lo is not None else (default[0] if default else None)
    hi = args.v_hi if args.v_hi is not None else (default[1] if default else None)
    if lo is None or hi is None:
        raise RailFmuError("give both --v-lo and --v-hi [m/s] for this model (its default interval depends on "
                           "the case)")
    if not (math.isfinite(lo) and math.isfinite(hi) and 0 < lo < hi):
        raise RailFmuError(f"--v-lo = {lo!r} m/s and --v-hi = {hi!r} m/s must satisfy 0 < v-lo < v-hi")
    return (lo, hi)


def cmd_critical_speed(args: argparse.Namespace) -> int:
    from ..cli import format_table

    defs = _DEFS[args.definition] if args.definition in _DEFS else (args.definition,)
    ov = _overrides(args.set)
    say = (lambda m: print(f"... {m}", file=sys.stderr, flush=True)) if not args.json else None
    if args.model == "bogie12":
        rows = bogie12_rows(args.params, ov, defs, _speed_range(args, BOGIE12_RANGE))
    elif args.model == "vehicle":
        rows = vehicle_rows(args.params, ov, defs, args.carbody, _speed_range(args, BOGIE12_RANGE))
    else:
        rows = roller_rig_rows(args.params, ov, defs, progress=say, v_range=_speed_range(args, None))
    if args.json:
        clean = [{k: (None if isinstance(v, float) and not math.isfinite(v) else v) for k, v in r.items()}
                 for r in rows]
        print(json.dumps({"model": args.model, "rows": clean}, indent=2, default=str))
        return 0

    def f(v, nd=2):
        return "-" if v is None or (isinstance(v, float) and not math.isfinite(v)) else f"{v:.{nd}f}"
    table = [(r["case"], r["definition"], f(r["V_cr_m_s"]), f(r["V_cr_km_h"], 1), f(r["frequency_Hz"]),
              f(r.get("paper_m_s"), 1)) for r in rows]
    print(format_table(table, ("case", "definition", "V_cr [m/s]", "V_cr [km/h]", "f [Hz]", "paper [m/s]")))
    for r in rows:
        if "modes_at_V_cr" in r:
            print(f"\nmodes of the vehicle at {f(r['V_cr_km_h'], 1)} km/h (tangent track):")
            print(format_table([(m["mode"], f(m["frequency_Hz"], 3), f(m["damping_percent"], 1), m["eigenvalue"])
                                for m in r["modes_at_V_cr"]], ("mode", "f [Hz]", "damping [%]", "eigenvalue")))
    if args.model == "roller_rig" and "nonlinear" not in defs:
        print("\nThe paper's speeds are nonlinear ones (hunting from the +-5.5 mm start); "
              "'railfmu critical-speed --definition both' adds them (a few minutes).")
    return 0
