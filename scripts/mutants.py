"""A mutation run: applies one-line mutations of the product, one at a time, and runs the tests
that should catch each. A surviving mutant of the solver, the model, the FMU adapter or the FMI
layer gets a test or a written reason (`reason` below).

    scripts/mutants [--only NAME ...] [--list]

Works in a temporary git worktree of HEAD with its own target directory, so the checkout is
never touched; about 3 minutes per mutant here (a release build without LTO of the FMUs and
the tests, then the tests).
Prints one line per mutant and a summary: caught / survived (with reason) / survived.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


@dataclass(frozen=True)
class Mutant:
    name: str
    path: str
    old: str
    new: str
    #: "rust": the cargo tests (with the FMUs rebuilt from the mutated source); "fmu": also
    #: pytest without the wagon; "vehicle": also the wagon tests.
    scope: str = "fmu"
    #: Why a survivor is acceptable (an equivalent mutant, an unreachable guard); empty: none.
    reason: str = ""


MUTANTS = [
    Mutant("rollback-after-refused-step", "crates/fmi-core/src/model.rs",
           "    if result.is_err() {\n        *model = before;\n    }",
           "    drop(before);"),
    Mutant("tie-break-at-contact-loss", "src/solver/simulator/stick.rs",
           "if up[0].abs() >= down[0].abs() {", "if up[0].abs() < down[0].abs() {", "rust"),
    Mutant("warnings-dropped-with-event-logging", "crates/fmi2-slave/src/logging.rs",
           "LogCategory::Warning | LogCategory::Notice => self.warnings,",
           "LogCategory::Warning | LogCategory::Notice => self.warnings && !self.events,"),
    Mutant("root-tolerance-raised", "src/solver/events.rs",
           "const ROOT_TOLERANCE: f64 = 1e-14;", "const ROOT_TOLERANCE: f64 = 1e-9;"),
    Mutant("friction-sign-in-balance", "src/model/contact.rs",
           "    let ms = pat.side_frame_sliding_sign * p.friction_coefficient_wedge_side_frame;\n"
           "    let mub = pat.bolster_sliding_sign * p.friction_coefficient_wedge_bolster;\n"
           "    // Column force",
           "    let ms = -pat.side_frame_sliding_sign * p.friction_coefficient_wedge_side_frame;\n"
           "    let mub = pat.bolster_sliding_sign * p.friction_coefficient_wedge_bolster;\n"
           "    // Column force", "rust"),
    Mutant("length-limit-lifted", "src/model/limits.rs",
           "pub const MAX_LENGTH: f64 = 1e3;", "pub const MAX_LENGTH: f64 = 1e300;"),
    Mutant("event-bound-lifted", "src/solver/simulator/advance.rs",
           "const EVENTS_PER_ADVANCE: f64 = 256.0;", "const EVENTS_PER_ADVANCE: f64 = 1e12;",
           reason="a guard: no motion within the limits reaches the bound (it only stops a "
                  "Zeno or precision-lost motion, which valid input cannot produce)"),
    Mutant("input-derivatives-kept-after-step", "src/fmu/mod.rs",
           "        self.settings.inputs.clear_derivatives();\n        // An episode ends",
           "        // An episode ends"),
    Mutant("outputs-not-checked-after-set", "crates/fmi2-slave/src/instance/mod.rs",
           "        if !self.initialized() {\n            return Ok(());",
           "        if self.initialized() || true {\n            return Ok(());",
           reason="no input within the limits makes an output non-finite at once: the check is "
                  "the last line of defence behind the input bounds"),
    Mutant("null-logger-accepted", "crates/fmi2-slave/src/exports/lifecycle.rs",
           "        if logger_fn.is_none() {\n            return std::ptr::null_mut();",
           "        if logger_fn.is_none() && false {\n            return std::ptr::null_mut();"),
    Mutant("crc-ignored", "crates/fmi-core/src/state_blob.rs",
           "if crc32fast::hash(body) != crc {", "if crc32fast::hash(body) == crc && false {"),
    Mutant("period-counted-twice", "src/solver/simulator/advance.rs",
           "self.state.completed_periods += 1;", "self.state.completed_periods += 2;"),
    Mutant("gravity-sign-car-body", "crates/vehicle/src/car_body/mod.rs",
           "a[(1, ONE)] -= params.gravity;", "a[(1, ONE)] += params.gravity;", "vehicle"),
    Mutant("inputs-decided-per-value", "src/fmu/mod.rs",
           "        } else {\n            self.mark_inputs_pending();",
           "        } else {\n"
           "            if let Some(sim) = &mut self.sim {\n"
           "                let t = sim.state().time;\n"
           "                sim.set_inputs(self.settings.trajectory(t));\n"
           "            }\n"
           "            self.mark_inputs_pending();"),
    Mutant("library-unmapped-on-dlclose", "crates/fmi2-link/src/lib.rs",
           '"cargo:rustc-cdylib-link-arg=-Wl,-z,nodelete"', '"cargo:rustc-cdylib-link-arg=-Wl,-z,now"'),
    Mutant("car-body-operators-reused-too-widely", "crates/vehicle/src/car_body/mod.rs",
           "let tolerance = 4.0 * f64::EPSILON * (self.time.abs() + h);",
           "let tolerance = 1e-5 * h;", "rust"),
    Mutant("communication-point-tolerance", "crates/fmi-core/src/checks.rs",
           "(tc - t).abs() <= 1e-9 * t.abs().max(1.0)", "(tc - t).abs() <= 1e-3 * t.abs().max(1.0)"),
]


def run(cmd, cwd, env, log):
    log.write(f"$ {' '.join(cmd)}\n")
    log.flush()
    return subprocess.run(cmd, cwd=cwd, env=env, stdout=log, stderr=subprocess.STDOUT).returncode


def try_mutant(m: Mutant, work: Path, env, log) -> str:
    target = work / m.path
    text = target.read_text()
    if text.count(m.old) != 1:
        return "stale (the original text is not found exactly once)"
    target.write_text(text.replace(m.old, m.new))
    try:
        if run(["cargo", "build", "--release", "--workspace", "-q"], work, env, log) != 0:
            return "did not build"
        # The FMUs always: the Rust host tests and the fuzzer load them.
        if run(["scripts/build-fmu", "--host-only"], work, env, log) != 0:
            return "did not build"
        rust = ["cargo", "test", "--release", "--workspace", "-q", "--no-fail-fast"]
        if run(rust, work, env, log) != 0:
            return "caught"
        if m.scope == "rust":
            return "survived"
        py = [str(ROOT / ".venv" / "bin" / "python"), "-m", "pytest", "-q", "-x",
              "-p", "no:cacheprovider", "tests/python"]
        if m.scope != "vehicle":
            py.append("--ignore=tests/python/test_vehicle.py")
        return "caught" if run(py, work, env, log) != 0 else "survived"
    finally:
        target.write_text(text)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--only", nargs="*", help="mutant names")
    ap.add_argument("--list", action="store_true")
    args = ap.parse_args()
    chosen = [m for m in MUTANTS if not args.only or m.name in args.only]
    if args.list:
        for m in chosen:
            print(f"{m.name:40} {m.path}")
        return 0
    with tempfile.TemporaryDirectory(prefix="fw-mutants-") as tmp:
        work = Path(tmp) / "tree"
        subprocess.run(["git", "worktree", "add", "--detach", "-q", str(work), "HEAD"],
                       cwd=ROOT, check=True)
        # Without LTO and with parallel codegen a mutant rebuilds in a fraction of the time;
        # the tests compare against references, not against bits of one build.
        env = dict(os.environ, CARGO_TARGET_DIR=str(work / "target"),
                   CARGO_PROFILE_RELEASE_LTO="false", CARGO_PROFILE_RELEASE_CODEGEN_UNITS="16",
                   CARGO_PROFILE_RELEASE_INCREMENTAL="true")
        log_path = ROOT / "target" / "mutants.log"
        log_path.parent.mkdir(exist_ok=True)
        counts = {"caught": 0, "survived (reason)": 0, "survived": 0, "other": 0}
        try:
            with open(log_path, "w") as log:
                for m in chosen:
                    t0 = time.monotonic()
                    log.write(f"\n=== {m.name}\n")
                    verdict = try_mutant(m, work, env, log)
                    if verdict == "survived" and m.reason:
                        verdict = "survived (reason)"
                    counts[verdict if verdict in counts else "other"] += 1
                    note = f"  [{m.reason}]" if verdict == "survived (reason)" else ""
                    print(f"{verdict:18} {m.name:40} {time.monotonic() - t0:6.0f} s{note}",
                          flush=True)
        finally:
            subprocess.run(["git", "worktree", "remove", "--force", str(work)], cwd=ROOT)
        print(f"mutants: {len(chosen)}; caught {counts['caught']}, survived with a written "
              f"reason {counts['survived (reason)']}, survived {counts['survived']}, "
              f"other {counts['other']} (log: {log_path})")
        return 1 if counts["survived"] or counts["other"] else 0


if __name__ == "__main__":
    sys.exit(main())
