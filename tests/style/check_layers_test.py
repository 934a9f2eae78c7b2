#!/usr/bin/env python3
"""check_layers.py finds what it is meant to find: a small tree per rule, with one violation each
(and one clean tree), checked by the exit code and the message."""
import pathlib
import subprocess
import sys
import tempfile

HERE = pathlib.Path(__file__).resolve().parent
CASES = {
    "clean": ({"experiments/records/src/a.cpp": '#include "octane/experiments/harness/x.hpp"',
               "core/include/octane/core/x.hpp": ""}, None),
    "layer": ({"models/simple/src/a.cpp": '#include "octane/formulations/lqr/x.hpp"'},
              "a layer above"),
    "adapter": ({"solvers/ipopt/src/a.cpp": '#include "octane/solvers/nlopt/x.hpp"'},
                "includes the adapter"),
    "harness includes records": (
        {"experiments/harness/src/a.cpp": '#include "octane/experiments/records/dump.hpp"'},
        "experiments/harness includes experiments/records"),
    "harness includes batch": (
        {"experiments/harness/include/octane/experiments/harness/a.hpp":
         '#include "octane/experiments/batch/sweep.hpp"'},
        "experiments/harness includes experiments/batch"),
    "batch includes rover": (
        {"experiments/batch/src/a.cpp": '#include "octane/experiments/rover/x.hpp"'},
        "experiments/batch includes experiments/rover"),
    "flat header": ({"solvers/riccati/include/octane/solvers/riccati.hpp": ""},
                    "expected under include/octane/solvers/riccati/"),
}


def main() -> int:
    failures = 0
    for name, (files, expected) in CASES.items():
        with tempfile.TemporaryDirectory() as tmp:
            root = pathlib.Path(tmp)
            for layer in ("core", "models", "solvers", "formulations", "experiments"):
                (root / layer).mkdir()
            for path, text in files.items():
                (root / path).parent.mkdir(parents=True, exist_ok=True)
                (root / path).write_text(text + "\n")
            run = subprocess.run([sys.executable, str(HERE / "check_layers.py"), tmp],
                                 capture_output=True, text=True)
            ok = run.returncode == 0 if expected is None else \
                run.returncode == 1 and expected in run.stdout
            if not ok:
                failures += 1
                print(f"FAIL {name}: exit {run.returncode}\n{run.stdout}{run.stderr}")
            else:
                print(f"ok   {name}")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
