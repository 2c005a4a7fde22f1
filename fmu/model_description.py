"""Post-processing of pythonfmu's modelDescription.xml into a complete FMI 2.0 description:
``UnitDefinitions`` (SI base-unit exponents, degrees as the display unit of radians), the unit
of every Real variable, and the ``InitialUnknowns`` of the model structure (the outputs and
calculated parameters, which pythonfmu leaves out)."""

from __future__ import annotations

import zipfile
from pathlib import Path
from xml.dom.minidom import parseString
from xml.etree import ElementTree as ET

__all__ = ["UNITS", "complete_model_description", "rewrite_fmu_entry"]

# unit -> SI base-unit exponents (kg, m, s, rad)
UNITS = {
    "m": {"m": 1}, "rad": {"rad": 1}, "rad/s": {"rad": 1, "s": -1}, "m/s": {"m": 1, "s": -1},
    "N": {"kg": 1, "m": 1, "s": -2}, "1/s": {"s": -1}, "1": {}, "s": {"s": 1},
}
_DEG = {"rad": 57.29577951308232, "rad/s": 57.29577951308232}


def complete_model_description(xml: bytes, units: dict[str, str]) -> bytes:
    """The description with ``units`` (variable name -> unit, every Real variable) added."""
    root = ET.fromstring(xml)
    variables = root.find("ModelVariables")
    used = []
    for sv in variables.findall("ScalarVariable"):
        real = sv.find("Real")
        if real is None:
            continue
        name = sv.get("name")
        if name not in units:
            raise ValueError(f"model description: no unit for Real variable {name!r}")
        unit = units[name]
        if unit not in UNITS:
            raise ValueError(f"model description: unit {unit!r} of {name!r} not in {sorted(UNITS)}")
        real.set("unit", unit)
        if unit in _DEG:
            real.set("displayUnit", "deg" if unit == "rad" else "deg/s")
        if unit not in used:
            used.append(unit)
    defs = ET.Element("UnitDefinitions")
    for unit in used:
        u = ET.SubElement(defs, "Unit", name=unit)
        ET.SubElement(u, "BaseUnit", {k: str(v) for k, v in UNITS[unit].items()})
        if unit in _DEG:
            ET.SubElement(u, "DisplayUnit", name="deg" if unit == "rad" else "deg/s", factor=repr(_DEG[unit]))
    children = list(root)
    at = children.index(root.find("CoSimulation")) + 1
    root.insert(at, defs)
    structure = root.find("ModelStructure")
    for old in structure.findall("InitialUnknowns"):
        structure.remove(old)
    initial = ET.SubElement(structure, "InitialUnknowns")
    for i, sv in enumerate(variables.findall("ScalarVariable"), start=1):
        causality, init = sv.get("causality"), sv.get("initial")
        if causality in ("output", "calculatedParameter") and init in (None, "calculated", "approx"):
            ET.SubElement(initial, "Unknown", index=str(i))
    return parseString(ET.tostring(root, encoding="UTF-8")).toprettyxml(encoding="UTF-8", indent="  ")


def rewrite_fmu_entry(fmu: Path, entries: dict[str, bytes | None]) -> None:
    """Replace, add (bytes) or remove (None) the named entries of the zip archive ``fmu``,
    written to a partial file renamed over it."""
    tmp = fmu.with_suffix(".fmu.part")
    try:
        with zipfile.ZipFile(fmu) as src, zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as dst:
            for item in src.infolist():
                if item.filename not in entries:
                    dst.writestr(item, src.read(item.filename))
            for name, data in entries.items():
                if data is not None:
                    dst.writestr(name, data)
        tmp.replace(fmu)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
