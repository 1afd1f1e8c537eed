"""Cost of one fmi2DoStep of the CarBody FMU through fmpy's FMU2Slave, median of 5 runs of
20 000 steps with the eight bolster inputs set every step:

* "fixed host step": h = 1e-4 s at tc = k h, the grid a master computes (the effective steps
  (tc + h) - t differ from h in the last bits);
* "cache hit": h = 2^-13 s, whose sums are exact, so every step has the same length and the
  step operators (matrix exponentials) are computed once;
* "fresh operators": h alternating between two sizes, so every step computes them anew.

The first must stay within 2x of the second (issue #14); the third shows what a miss costs.
"""

import argparse
import statistics
import time

import fmudriver

FMU = str(fmudriver.fmu_path("CarBody"))
STEPS = 20_000


def run(fmu, steps):
    inputs = [v.valueReference for v in fmu.md.modelVariables if v.causality == "input"]
    slave = fmu.instantiate("bench", log="print").init()
    s = slave.fmu
    values = [0.0] * len(inputs)
    t = 0.0
    t0 = time.perf_counter()
    for k, h in enumerate(steps):
        values[0] = 1e-4 * (k % 7)
        s.setReal(inputs, values)
        s.doStep(currentCommunicationPoint=t, communicationStepSize=h)
        t = t + h if h != 1e-4 else (k + 1) * 1e-4
    wall = time.perf_counter() - t0
    slave.close()
    return wall / len(steps)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--fmu", default=FMU, help="the CarBody FMU (default: the built one)")
    with fmudriver.extract(ap.parse_args().fmu) as fmu:
        cases = {
            "fixed host step (1e-4 s at tc = k h)": [1e-4] * STEPS,
            "cache hit (2^-13 s, exact sums)": [2.0 ** -13] * STEPS,
            "fresh operators (alternating sizes)": [2.0 ** -13, 2.0 ** -14] * (STEPS // 20),
        }
        medians = {}
        for name, steps in cases.items():
            medians[name] = statistics.median(run(fmu, steps) for _ in range(5))
            print(f"CarBody {name}: median {medians[name] * 1e6:.2f} us per step")
        fixed, hit = list(medians.values())[:2]
        print(f"fixed host step / cache hit: {fixed / hit:.2f}x")


if __name__ == "__main__":
    main()
