"""The wagon as an SSP package (SSP 1.0 System Structure Description) and its run by fmpy.ssp.

`write_ssp()` packs target/fmu/Wagon.ssp: SystemStructure.ssd with six components (track,
four friction wedges, car body) and 24 connections, the three FMUs under resources/, and the
parameter values both as an inline ssv:ParameterSet per component (the SSP way, for other
tools) and as resources/Wagon.ssv. Every inline set has the same name, PARAMETER_SET: ecos
applies the bindings of the one set name passed to its init() (sets are grouped by name over
all components), libcosim those of each component's first set; a set per component name would
leave ecos on the defaults. fmpy 0.3.32 parses but does not apply parameter bindings, so
`run_ssp()` hands the same values to `simulate_ssp` as its `parameter_set`. With
`proxy=True` the components' sources are ecos's `proxyfmu://localhost?file=...` URIs (each FMU
in its own process; only ecos reads those). fmpy.ssp's result holds only connectors, so each
wedge also has an unconnected Integer output connector stick_count.

fmpy.ssp runs a fixed-step Jacobi master with zero-order hold: it never sets input
derivatives, sets every input to 0 in the first step, records each row after the step but
labels it with the step's start time, and often takes one step past stop_time. The wiring
exchanges deviations from the loaded static state (bolster_static_load carries the car body's
weight), so the zero first-step inputs are exact.
"""

from __future__ import annotations

import os
import zipfile
from xml.sax.saxutils import quoteattr

import numpy as np

import vehicle as v

#: The name of every component's inline parameter set (see the module docstring).
PARAMETER_SET = "Wagon"
#: Connectors of type Integer (all others are Real).
INTEGER_CONNECTORS = ("stick_count",)

SSD_NS = ('xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon" '
          'xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription" '
          'xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues"')


def components(car=v.CAR_BODY, susp=v.SUSPENSION, track=v.TRACK):
    """{component: (fmu id, parameters, [(connector, kind)])}."""
    fw_par = v.loaded_suspension(car, susp)
    out = {"track": ("TrackIrregularity", dict(track),
                     [(f"{s}_side_frame_{q}", "output") for s in v.SIDES
                      for q in ("displacement", "velocity", "acceleration")])}
    for s in v.SHORT:
        out["fw" + s] = ("FrictionWedge", dict(fw_par), [
            ("side_frame_displacement", "input"), ("side_frame_velocity", "input"),
            ("side_frame_acceleration", "input"), ("bolster_external_force", "input"),
            ("bolster_absolute_displacement", "output"), ("bolster_absolute_velocity", "output"),
            ("bolster_displacement", "output"), ("force_on_side_frame", "output"),
            ("friction_energy", "output"), ("stick_count", "output")])
    cb_conn = []
    for s in v.SIDES:
        cb_conn += [(f"{s}_bolster_displacement", "input"), (f"{s}_bolster_velocity", "input")]
    cb_conn += [("front_bolster_force_per_side", "output"), ("rear_bolster_force_per_side", "output"),
                ("bounce_displacement", "output"), ("pitch_angle", "output"),
                ("front_acceleration", "output"), ("rear_acceleration", "output"),
                ("bounce_acceleration", "output")]
    out["cb"] = ("CarBody", dict(car), cb_conn)
    return out


def connections():
    """(start component, connector, end component, connector)."""
    out = []
    for s, short in zip(v.SIDES, v.SHORT):
        for q in ("displacement", "velocity", "acceleration"):
            out.append(("track", f"{s}_side_frame_{q}", "fw" + short, f"side_frame_{q}"))
        out.append(("fw" + short, "bolster_absolute_displacement", "cb", f"{s}_bolster_displacement"))
        out.append(("fw" + short, "bolster_absolute_velocity", "cb", f"{s}_bolster_velocity"))
        bogie = "front" if short.startswith("F") else "rear"
        out.append(("cb", f"{bogie}_bolster_force_per_side", "fw" + short, "bolster_external_force"))
    return out


def _value(name, value):
    if isinstance(value, int) and not isinstance(value, bool):
        return f'<ssv:Parameter name={quoteattr(name)}><ssv:Integer value="{value}"/></ssv:Parameter>'
    return f'<ssv:Parameter name={quoteattr(name)}><ssv:Real value="{value!r}"/></ssv:Parameter>'


def _source(ident: str, proxy: bool) -> str:
    path = f"resources/{ident}.fmu"
    return f"proxyfmu://localhost?file={path}" if proxy else path


def ssd_xml(comps, proxy: bool = False) -> str:
    lines = ['<?xml version="1.0" encoding="UTF-8"?>',
             f'<ssd:SystemStructureDescription version="1.0" name="Wagon" {SSD_NS}>',
             '  <ssd:System name="Wagon">', '    <ssd:Elements>']
    for name, (ident, params, conns) in comps.items():
        source = quoteattr(_source(ident, proxy))
        lines.append(f'      <ssd:Component name="{name}" source={source} '
                     'type="application/x-fmu-sharedlibrary">')
        lines.append('        <ssd:Connectors>')
        for c, kind in conns:
            typ = "Integer" if c in INTEGER_CONNECTORS else "Real"
            lines.append(f'          <ssd:Connector name="{c}" kind="{kind}">'
                         f'<ssc:{typ}/></ssd:Connector>')
        lines.append('        </ssd:Connectors>')
        lines.append('        <ssd:ParameterBindings><ssd:ParameterBinding><ssd:ParameterValues>')
        lines.append(f'          <ssv:ParameterSet version="1.0" name="{PARAMETER_SET}">'
                     '<ssv:Parameters>')
        for k, val in params.items():
            lines.append('            ' + _value(k, val))
        lines.append('          </ssv:Parameters></ssv:ParameterSet>')
        lines.append('        </ssd:ParameterValues></ssd:ParameterBinding></ssd:ParameterBindings>')
        lines.append('      </ssd:Component>')
    lines.append('    </ssd:Elements>')
    lines.append('    <ssd:Connections>')
    for a, ca, b, cb in connections():
        lines.append(f'      <ssd:Connection startElement="{a}" startConnector="{ca}" '
                     f'endElement="{b}" endConnector="{cb}"/>')
    lines += ['    </ssd:Connections>', '  </ssd:System>',
              '  <ssd:DefaultExperiment startTime="0.0" stopTime="10.0"/>',
              '</ssd:SystemStructureDescription>', '']
    return "\n".join(lines)


def ssv_xml(comps) -> str:
    lines = ['<?xml version="1.0" encoding="UTF-8"?>',
             '<ssv:ParameterSet version="1.0" name="Wagon" '
             'xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues">',
             '  <ssv:Parameters>']
    for name, (_, params, _) in comps.items():
        for k, val in params.items():
            lines.append('    ' + _value(f"{name}.{k}", val))
    lines += ['  </ssv:Parameters>', '</ssv:ParameterSet>', '']
    return "\n".join(lines)


#: Where write_ssp() writes the package by default.
SSP_PATH = os.path.join(v.FMU_DIR, "Wagon.ssp")


def write_ssp(path=SSP_PATH, fmu_dir=v.FMU_DIR, proxy: bool = False, **model) -> str:
    """`model`: car, susp, track as for components() (default: the wagon of vehicle.py)."""
    comps = components(**model)
    with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED) as z:
        z.writestr("SystemStructure.ssd", ssd_xml(comps, proxy))
        z.writestr("resources/Wagon.ssv", ssv_xml(comps))
        for ident in sorted({c[0] for c in comps.values()}):
            z.write(os.path.join(fmu_dir, ident + ".fmu"), f"resources/{ident}.fmu")
    return path


def run_ssp(path: str, stop_time: float, h: float, **model):
    """Runs the package with fmpy.ssp; returns (times at the END of each step, result array).
    `model` must be that of write_ssp (fmpy.ssp ignores the package's parameter bindings)."""
    from fmpy.ssp.simulation import simulate_ssp
    from fmpy.ssp.ssd import Parameter, ParameterSet

    params = []
    for name, (_, values, _) in components(**model).items():
        for k, val in values.items():
            params.append(Parameter(name=f"{name}.{k}", value=str(val)))
    res = simulate_ssp(path, start_time=0.0, stop_time=stop_time, step_size=h,
                       parameter_set=ParameterSet(parameters=params))
    return np.asarray(res["time"]) + h, res
