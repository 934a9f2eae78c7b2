#!/usr/bin/python3
"""Checks scripts/robustness_table.py on a table.csv of the layout `octane sweep` writes: every
metric becomes a controller x fault table with the right cell in each place, --metrics selects,
--output writes the same text, and bad input gives a clear message and a non-zero exit code.

Usage: robustness_table_test.py SCRIPTS_DIR
"""

import os
import subprocess
import sys
import tempfile


def check(condition, message):
    if not condition:
        raise AssertionError(message)


def run(script, *args):
    return subprocess.run([sys.executable, script, *args], capture_output=True, text=True)


def main():
    script = os.path.join(sys.argv[1], "robustness_table.py")
    with tempfile.TemporaryDirectory() as tmp:
        with open(os.path.join(tmp, "table.csv"), "w") as f:
            f.write("point,fault,controller,e_norm_rms,failures\n")
            f.write("a1,none,LQR,0.5,0\n")
            f.write("a1,none,NMPC,0.25,0\n")
            f.write("b2,lost,LQR,1.5,3\n")
            f.write("b2,lost,NMPC,0.123456,nan\n")
        result = run(script, tmp)
        check(result.returncode == 0, result.stderr)
        out = result.stdout
        check("**e_norm_rms**" in out and "**failures**" in out, out)
        check("| controller | none | lost |" in out, out)
        check("| LQR | 0.5 | 1.5 |" in out, out)
        check("| NMPC | 0.25 | 0.123 |" in out, out)
        check("| NMPC | 0 | - |" in out, out)
        only = run(script, tmp, "--metrics", "failures", "--output", os.path.join(tmp, "t.md"))
        check(only.returncode == 0 and "e_norm_rms" not in only.stdout, only.stdout + only.stderr)
        with open(os.path.join(tmp, "t.md")) as f:
            check(f.read() == only.stdout, "the --output file differs from stdout")
        bad = run(script, tmp, "--metrics", "nope")
        check(bad.returncode != 0 and "unknown metric(s) nope" in bad.stderr, bad.stderr)
        missing = run(script, os.path.join(tmp, "absent"))
        check(missing.returncode != 0 and "cannot read" in missing.stderr, missing.stderr)
        axis = run(script, tmp, "--axis", "weighting")
        check(axis.returncode != 0 and "no column 'weighting'" in axis.stderr, axis.stderr)
    print("robustness_table.py: ok")


if __name__ == "__main__":
    main()
