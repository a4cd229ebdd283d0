"""Export a scenario as an SSP system (``SystemStructure.ssd``) that other FMI tools can run.

The export is a directory holding ``SystemStructure.ssd`` and the FMUs under
``fmus/``: the components, their parameter bindings (inline parameter sets,
with the scenario's constant inputs as initial values), the connections, and
the start, stop and communication step in the DefaultExperiment with the Open
Simulation Platform annotation ``osp:FixedStepAlgorithm baseStepSize`` that
libcosim reads. libcosim's fixed-step algorithm is Jacobi; the export says so in
a comment, and our runner gives the same numbers with ``algorithm = "jacobi"``.

References
----------
Modelica Association, System Structure and Parameterization (SSP) 1.0 (2019).
"""
from __future__ import annotations

import shutil
import xml.etree.ElementTree as ET
from pathlib import Path

from ..errors import ScenarioError
from .master import locate_fmu
from .scenario import Scenario

NS = {
    "ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
    "ssc": "http://ssp-standard.org/SSP1/SystemStructureCommon",
    "ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues",
    "osp": "http://opensimulationplatform.com/SSP/OSPAnnotations",
}


def _q(prefix: str, tag: str) -> str:
    return f"{{{NS[prefix]}}}{tag}"


def _variable_types(fmu: Path) -> dict[str, str]:
    from fmpy import read_model_description
    return {v.name: v.type for v in read_model_description(str(fmu), validate=False).modelVariables}


def export_ssp(sc: Scenario, out_dir: Path, fmu_dir: Path | None = None) -> Path:
    """Write ``out_dir/SystemStructure.ssd`` and copy the FMUs to ``out_dir/fmus``; returns the .ssd path."""
    for p, uri in NS.items():
        ET.register_namespace(p, uri)
    out_dir = Path(out_dir)
    (out_dir / "fmus").mkdir(parents=True, exist_ok=True)
    root = ET.Element(_q("ssd", "SystemStructureDescription"), {"name": sc.name, "version": "1.0"})
    system = ET.SubElement(root, _q("ssd", "System"), {"name": sc.name, "description": sc.description or sc.name})
    elements = ET.SubElement(system, _q("ssd", "Elements"))
    connected_in = {c.dst for c in sc.connections}
    connected_out = {c.src for c in sc.connections}
    for f in sc.fmus:
        src = locate_fmu(f.fmu, fmu_dir)
        dst = out_dir / "fmus" / src.name
        if src.resolve() != dst.resolve():
            shutil.copy2(src, dst)
        comp = ET.SubElement(elements, _q("ssd", "Component"),
                             {"name": f.instance, "source": f"fmus/{src.name}",
                              "type": "application/x-fmu-sharedlibrary"})
        cons = ET.SubElement(comp, _q("ssd", "Connectors"))
        for q in sorted(connected_in | connected_out):
            inst, var = q.split(".", 1)
            if inst == f.instance:
                c = ET.SubElement(cons, _q("ssd", "Connector"),
                                  {"name": var, "kind": "input" if q in connected_in else "output"})
                ET.SubElement(c, _q("ssc", "Real"))
        values = dict(f.parameters)
        values.update({q.split(".", 1)[1]: v for q, v in sc.inputs.items() if q.split(".", 1)[0] == f.instance})
        types = _variable_types(src)
        for k in values:
            if k not in types:
                raise ScenarioError(f"{sc.where()}: FMU instance {f.instance!r} ({src.name}) has no variable {k!r}")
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
    ex = ET.SubElement(root, _q("ssd", "DefaultExperiment"), {"startTime": repr(sc.start), "stopTime": repr(sc.stop)})
    anns = ET.SubElement(ex, _q("ssd", "Annotations"))
    ann = ET.SubElement(anns, _q("ssc", "Annotation"), {"type": "com.opensimulationplatform"})
    alg = ET.SubElement(ann, _q("osp", "Algorithm"))
    ET.SubElement(alg, _q("osp", "FixedStepAlgorithm"), {"baseStepSize": repr(sc.step)})
    ET.indent(root)
    path = out_dir / "SystemStructure.ssd"
    body = ET.tostring(root, encoding="unicode")
    path.write_text('<?xml version="1.0" encoding="UTF-8"?>\n'
                    f"<!-- railfmu scenario {sc.name}: fixed-step Jacobi, step {sc.step:g} s -->\n" + body + "\n")
    return path
