"""Cost of one fmi2DoStep of the FrictionWedge FMU through fmpy's FMU2Slave (10 s at
15 mm / 7 Hz, 1 ms steps, all outputs read every step), and of simulate_fmu."""

import os
import shutil
import statistics
import tempfile
import time

import fmpy
from fmpy.fmi2 import FMU2Slave

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
FMU = os.path.join(ROOT, "target", "fmu", "FrictionWedge.fmu")


def run_slave(unzipped, md, read_outputs):
    vrs = [v.valueReference for v in md.modelVariables if v.causality == "output" and v.type == "Real"]
    s = FMU2Slave(guid=md.guid, unzipDirectory=unzipped, modelIdentifier=md.coSimulation.modelIdentifier,
                  instanceName="bench")
    s.instantiate()
    s.setupExperiment(startTime=0.0)
    s.enterInitializationMode()
    s.exitInitializationMode()
    t, h = 0.0, 1e-3
    t0 = time.perf_counter()
    for k in range(10_000):
        s.doStep(currentCommunicationPoint=t, communicationStepSize=h)
        t = (k + 1) * h
        if read_outputs:
            s.getReal(vrs)
    wall = time.perf_counter() - t0
    s.terminate()
    s.freeInstance()
    return wall


def main():
    md = fmpy.read_model_description(FMU)
    tmp = tempfile.mkdtemp()
    try:
        unzipped = fmpy.extract(FMU, tmp)
        for read in (False, True):
            walls = [run_slave(unzipped, md, read) for _ in range(5)]
            med = statistics.median(walls)
            what = "doStep + getReal of all Real outputs" if read else "doStep only"
            print(f"FMU2Slave, 10 000 steps ({what}): median {med*1e3:.1f} ms = {med/1e4*1e6:.2f} us per step")
        walls = []
        for _ in range(3):
            t0 = time.perf_counter()
            fmpy.simulate_fmu(FMU, stop_time=10.0, output_interval=1e-3)
            walls.append(time.perf_counter() - t0)
        print(f"simulate_fmu, 10 s at 1 ms: median {statistics.median(walls):.3f} s")
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()
