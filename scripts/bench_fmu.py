"""Cost of one fmi2DoStep of the FrictionWedge FMU through fmpy's FMU2Slave (10 s at
15 mm / 7 Hz, 1 ms steps, all outputs read every step), and of simulate_fmu."""

import statistics
import time

import fmpy

import fmudriver

FMU = str(fmudriver.fmu_path("FrictionWedge"))


def run_slave(fmu, read_outputs):
    vrs = [v.valueReference for v in fmu.md.modelVariables if v.causality == "output" and v.type == "Real"]
    slave = fmu.instantiate("bench", log="print").init()
    s = slave.fmu
    t, h = 0.0, 1e-3
    t0 = time.perf_counter()
    for k in range(10_000):
        s.doStep(currentCommunicationPoint=t, communicationStepSize=h)
        t = (k + 1) * h
        if read_outputs:
            s.getReal(vrs)
    wall = time.perf_counter() - t0
    slave.close()
    return wall


def main():
    with fmudriver.extract(FMU) as fmu:
        for read in (False, True):
            walls = [run_slave(fmu, read) for _ in range(5)]
            med = statistics.median(walls)
            what = "doStep + getReal of all Real outputs" if read else "doStep only"
            print(f"FMU2Slave, 10 000 steps ({what}): median {med*1e3:.1f} ms = {med/1e4*1e6:.2f} us per step")
        walls = []
        for _ in range(3):
            t0 = time.perf_counter()
            fmpy.simulate_fmu(FMU, stop_time=10.0, output_interval=1e-3)
            walls.append(time.perf_counter() - t0)
        print(f"simulate_fmu, 10 s at 1 ms: median {statistics.median(walls):.3f} s")


if __name__ == "__main__":
    main()
