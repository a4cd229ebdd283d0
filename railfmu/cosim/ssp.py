"""Export a scenario as an SSP system (``SystemStructure.ssd``) that other FMI tools can run.

The export is a directory holding ``SystemStructure.ssd`` and the FMUs under
``fmus/``: the components, their parameter bindings (inline parameter sets,
with the scenario's constant inputs as initial values), the connections, and
the start, stop and communication step in the DefaultExperiment with the Open
Simulation Platform annotation ``osp:FixedStepAlgorithm baseStepSize`` that
libcosim reads; and the same as one zipped ``<directory>.ssp`` beside it, whose
system carries OpenModelica's annotation (``oms:FixedStepMaster stepSize``)
without which OMSimulator refuses the system and aborts. libcosim and ecos
read the directory; OMSimulator reads only the archive.

So that every SSP tool runs the same system with its default settings, each
component with parameter values gets a copy of its FMU with those values
written in as its start values (``resources/railfmu_start.json``, read by the
FMU, and the ``start`` attributes of its modelDescription, under a new GUID):
ecos applies a parameter set only when one is named on its command line. The
bindings are in the .ssd too. The fixed-step masters of these tools are Jacobi;
a scenario run with Gauss-Seidel is exported as Jacobi and extrapolation of
inputs is dropped; every such change is reported through ``log`` (printed by
``railfmu export-ssp``) and in a comment of the .ssd. Our runner gives the same
numbers with ``algorithm = "jacobi"``.

References
----------
Modelica Association, System Structure and Parameterization (SSP) 1.0 (2019).
"""
from __future__ import annotations

import json
import shutil
import uuid
import xml.etree.ElementTree as ET
import zipfile
from pathlib import Path
from typing import Any, Callable, Mapping

from ..errors import ScenarioError
from .master import check_scenario, locate_fmu
from .results import write_atomically
from .scenario import Scenario

NS = {
    "ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
    "ssc": "http://ssp-standard.org/SSP1/SystemStructureCommon",
    "ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues",
    "osp": "http://opensimulationplatform.com/SSP/OSPAnnotations",
    "oms": "https://raw.githubusercontent.com/OpenModelica/OMSimulator/master/schema/oms.xsd",
}
#: Tolerances OMSimulator's annotation requires; its fixed-step master does not use them for FMUs that
#: step themselves (co-simulation), so they change no number.
OMS_TOLERANCE = 1e-4


def _q(prefix: str, tag: str) -> str:
    return f"{{{NS[prefix]}}}{tag}"


def _variable_types(fmu: Path) -> dict[str, str]:
    from fmpy import read_model_description
    return {v.name: v.type for v in read_model_description(str(fmu), validate=False).modelVariables}


def _start_text(t: str, v: Any) -> str:
    if t == "Boolean":
        return "true" if v else "false"
    if t in ("Integer", "Enumeration"):
        return str(int(v))
    if t == "Real":
        return repr(float(v))
    return str(v)


def bake_start_values(src: Path, dst: Path, values: Mapping[str, Any], types: Mapping[str, str]) -> None:
    """Copy the FMU ``src`` to ``dst`` with ``values`` as its start values, under a GUID of its own."""
    from ..fmu.adapter import START_FILE
    from ..fmu.build import NATIVE_CONFIG

    with zipfile.ZipFile(src) as z:
        items = [(i, z.read(i.filename)) for i in z.infolist()]
    md = ET.fromstring(dict((i.filename, d) for i, d in items)["modelDescription.xml"])
    old = md.get("guid")
    new = str(uuid.uuid5(uuid.NAMESPACE_URL, f"{old}:{json.dumps(dict(values), sort_keys=True, default=str)}"))
    md.set("guid", "{" + new + "}" if old.startswith("{") else new)
    for sv in md.iter("ScalarVariable"):
        name = sv.get("name")
        if name in values:
            for child in sv:
                if "start" in child.attrib or child.tag in ("Real", "Integer", "Boolean", "String"):
                    child.set("start", _start_text(types[name], values[name]))
    def write(fh) -> None:
        with zipfile.ZipFile(fh, "w", zipfile.ZIP_DEFLATED) as z:
            for info, data in items:
                if info.filename == "modelDescription.xml":
                    data = b'<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(md, encoding="utf-8")
                elif info.filename == NATIVE_CONFIG:
                    cfg = json.loads(data)
                    cfg["guid"] = md.get("guid")
                    data = json.dumps(cfg, indent=1, ensure_ascii=False).encode()
                elif info.filename == f"resources/{START_FILE}":
                    continue
                z.writestr(info, data)
            z.writestr(f"resources/{START_FILE}", json.dumps(dict(values), indent=1))
    write_atomically(dst, write, binary=True)


def export_ssp(sc: Scenario, out_dir: Path, fmu_dir: Path | None = None,
               log: Callable[[str], None] | None = print) -> Path:
    """Write ``out_dir/SystemStructure.ssd`` and the FMUs under ``out_dir/fmus``; returns the .ssd path.

    ``log`` receives one line per change the export makes to the scenario (None: silent). Every file is
    written through a temporary name (:func:`~railfmu.cosim.results.write_atomically`): a write that fails
    (a full disk, a file-size limit) ends the export with a message naming the file, and leaves no cut file.
    """
    try:
        return _export_ssp(sc, out_dir, fmu_dir, log)
    except OSError as e:
        raise ScenarioError(f"export-ssp: writing {e.filename} failed ({e.strerror or e}); nothing cut is left "
                            f"under that name: free space or raise the file-size limit, or give another "
                            f"--out") from None


def _export_ssp(sc: Scenario, out_dir: Path, fmu_dir: Path | None, log: Callable[[str], None] | None) -> Path:
    # the scenario passes the same gate as for 'railfmu run': names, types, units by dimension, choices, and
    # every value converted to its FMU variable's type and unit; before anything is written
    bound = check_scenario(sc, fmu_dir, runs_at_once=None)   # no budget: the export runs nothing
    changes: list[str] = []
    if sc.algorithm != "jacobi":
        changes.append(f"algorithm {sc.algorithm} -> jacobi: SSP tools' fixed-step masters (libcosim, ecos) are "
                       "Jacobi; 'railfmu run' with algorithm = \"jacobi\" gives the same numbers")
    if getattr(sc, "extrapolate", False):
        changes.append("extrapolate = true is dropped: SSP has no input extrapolation")
    for p, uri in NS.items():
        ET.register_namespace(p, uri)
    out_dir = Path(out_dir)
    try:
        (out_dir / "fmus").mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise ScenarioError(f"--out: cannot create {str(out_dir / 'fmus')!r} ({e.strerror or e}); give a folder "
                            f"you can write to") from None
    root = ET.Element(_q("ssd", "SystemStructureDescription"), {"name": sc.name, "version": "1.0"})
    system = ET.SubElement(root, _q("ssd", "System"), {"name": sc.name, "description": sc.description or sc.name})
    elements = ET.SubElement(system, _q("ssd", "Elements"))
    used: list[str] = []     # the FMU files the components name
    connected_in = {c.dst for c in sc.connections}
    connected_out = {c.src for c in sc.connections}
    for f in sc.fmus:
        src = locate_fmu(f.fmu, fmu_dir)
        values = {v.name: x for v, x in bound.params[f.instance].items()}
        values.update({v.name: x for v, x in bound.const_inputs[f.instance].items()})
        types = _variable_types(src)
        if values:
            dst = out_dir / "fmus" / f"{src.stem}_{f.instance}.fmu"
            bake_start_values(src, dst, values, types)
            changes.append(f"{f.instance}: its parameter values are also the start values of its own copy "
                           f"fmus/{dst.name}, so that tools that apply no parameter set by default (ecos) run them")
        else:
            dst = out_dir / "fmus" / src.name
            if src.resolve() != dst.resolve():
                with src.open("rb") as fin:
                    write_atomically(dst, lambda fh: shutil.copyfileobj(fin, fh), binary=True)
        used.append(dst.name)
        comp = ET.SubElement(elements, _q("ssd", "Component"),
                             {"name": f.instance, "source": f"fmus/{dst.name}",
                              "type": "application/x-fmu-sharedlibrary"})
        cons = ET.SubElement(comp, _q("ssd", "Connectors"))
        for q in sorted(connected_in | connected_out):
            inst, var = q.split(".", 1)
            if inst == f.instance:
                c = ET.SubElement(cons, _q("ssd", "Connector"),
                                  {"name": var, "kind": "input" if q in connected_in else "output"})
                ET.SubElement(c, _q("ssc", "Real"))
        if values:
            pbs = ET.SubElement(comp, _q("ssd", "ParameterBindings"))
            pb = ET.SubElement(pbs, _q("ssd", "ParameterBinding"))
            pv = ET.SubElement(pb, _q("ssd", "ParameterValues"))
            ps = ET.SubElement(pv, _q("ssv", "ParameterSet"), {"version": "1.0", "name": f"{f.instance}_values"})
            params = ET.SubElement(ps, _q("ssv", "Parameters"))
            for k, v in values.items():
                # the element type is the FMU variable's, not the one the TOML value happened to be written in
                p = ET.SubElement(params, _q("ssv", "Parameter"), {"name": k})
                t = types[k]
                if t == "Boolean":
                    ET.SubElement(p, _q("ssv", "Boolean"), {"value": "true" if v else "false"})
                elif t in ("Integer", "Enumeration"):
                    ET.SubElement(p, _q("ssv", "Integer"), {"value": str(int(v))})
                elif t == "Real":
                    ET.SubElement(p, _q("ssv", "Real"), {"value": repr(float(v))})
                else:
                    ET.SubElement(p, _q("ssv", "String"), {"value": str(v)})
    conns = ET.SubElement(system, _q("ssd", "Connections"))
    for c in sc.connections:
        si, sv = c.src.split(".", 1)
        di, dv = c.dst.split(".", 1)
        ET.SubElement(conns, _q("ssd", "Connection"),
                      {"startElement": si, "startConnector": sv, "endElement": di, "endConnector": dv})
    _oms_annotation(system, sc.step)
    ex = ET.SubElement(root, _q("ssd", "DefaultExperiment"), {"startTime": repr(sc.start), "stopTime": repr(sc.stop)})
    anns = ET.SubElement(ex, _q("ssd", "Annotations"))
    ann = ET.SubElement(anns, _q("ssc", "Annotation"), {"type": "com.opensimulationplatform"})
    alg = ET.SubElement(ann, _q("osp", "Algorithm"))
    ET.SubElement(alg, _q("osp", "FixedStepAlgorithm"), {"baseStepSize": repr(sc.step)})
    ET.indent(root)
    path = out_dir / "SystemStructure.ssd"
    body = ET.tostring(root, encoding="unicode")
    notes = "".join(f"\n     changed: {c.replace('--', '-')}" for c in changes)
    write_atomically(path, lambda fh: fh.write('<?xml version="1.0" encoding="UTF-8"?>\n'
                                               f"<!-- railfmu scenario {sc.name}: fixed-step Jacobi, step "
                                               f"{sc.step:g} s{notes} -->\n" + body + "\n"))
    archive = write_archive(out_dir, used)
    if log:
        for c in changes:
            log(f"export-ssp: changed: {c}")
        log(f"export-ssp: also as one archive {archive} (OMSimulator reads only that form)")
    return path


def _oms_annotation(system: ET.Element, step: float) -> None:
    """OpenModelica's annotation of a system (the last child of ``ssd:System``, as the schema orders it):
    its fixed-step master and step, which OMSimulator needs to build the system."""
    anns = ET.SubElement(system, _q("ssd", "Annotations"))
    ann = ET.SubElement(anns, _q("ssc", "Annotation"), {"type": "org.openmodelica"})
    info = ET.SubElement(ET.SubElement(ann, _q("oms", "Annotations")), _q("oms", "SimulationInformation"))
    ET.SubElement(info, _q("oms", "FixedStepMaster"),
                  {"description": "oms-ma", "stepSize": repr(step), "absoluteTolerance": repr(OMS_TOLERANCE),
                   "relativeTolerance": repr(OMS_TOLERANCE)})


def archive_path(out_dir: Path) -> Path:
    """The zipped SSP written beside an export directory: ``<dir>.ssp``."""
    out_dir = Path(out_dir)
    return out_dir.parent / f"{out_dir.name}.ssp"


def write_archive(out_dir: Path, fmus: list[str]) -> Path:
    """Zip an export directory (``SystemStructure.ssd`` at the root, the FMU files ``fmus`` under ``fmus/``)
    into :func:`archive_path`; written to a temporary name first, so a reader never sees half an archive."""
    out_dir = Path(out_dir)
    dest = archive_path(out_dir)
    def write(fh) -> None:
        with zipfile.ZipFile(fh, "w", zipfile.ZIP_DEFLATED) as z:
            z.write(out_dir / "SystemStructure.ssd", "SystemStructure.ssd")
            for name in sorted(set(fmus)):
                z.write(out_dir / "fmus" / name, f"fmus/{name}", compress_type=zipfile.ZIP_STORED)   # zips already
    return write_atomically(dest, write, binary=True)
