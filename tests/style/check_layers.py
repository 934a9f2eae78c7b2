#!/usr/bin/env python3
"""The include graph against docs/architecture.md's layers.

Each top folder is one layer; a file may include octane headers of its own layer and of the
layers below it only:

    core          <- (nothing)
    models        <- core
    solvers       <- core
    formulations  <- core, models, solvers
    experiments   <- core, models, solvers, formulations

Within solvers/, an adapter of one third-party library (sundials, ipopt, nlopt, sparse, blas)
includes no other adapter, so each can be left out of a build on its own. Prints every
violation as FILE:LINE: what, and exits 1 when there is one.

Usage: check_layers.py SOURCE_DIR
"""
import pathlib
import re
import sys

LAYERS = {
    "core": set(),
    "models": {"core"},
    "solvers": {"core"},
    "formulations": {"core", "models", "solvers"},
    "experiments": {"core", "models", "solvers", "formulations"},
}
ADAPTERS = {"sundials", "ipopt", "nlopt", "sparse", "blas"}
INCLUDE = re.compile(r'^\s*#\s*include\s*[<"]octane/([a-z_]+)/([a-z_]+)?')


def main() -> int:
    if len(sys.argv) != 2:
        print(__doc__)
        return 2
    root = pathlib.Path(sys.argv[1])
    violations = []
    checked = 0
    for layer, allowed in LAYERS.items():
        for path in sorted((root / layer).rglob("*")):
            if path.suffix not in {".hpp", ".cpp", ".h", ".in"} or not path.is_file():
                continue
            checked += 1
            parts = path.relative_to(root / layer).parts
            adapter = parts[0] if layer == "solvers" and parts[0] in ADAPTERS else None
            for number, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
                m = INCLUDE.match(line)
                if not m:
                    continue
                target, sub = m.group(1), m.group(2)
                where = f"{path.relative_to(root)}:{number}"
                if target not in LAYERS:
                    continue  # octane/testing/... and the like belong to the tests
                if target != layer and target not in allowed:
                    violations.append(f"{where}: {layer}/ includes octane/{target}/ (a layer above)")
                elif adapter is not None and target == "solvers" and sub in ADAPTERS \
                        and sub != adapter:
                    violations.append(f"{where}: solvers/{parts[0]} includes the adapter "
                                      f"solvers/{sub}")
    for v in violations:
        print(v)
    print(f"check_layers: {checked} files, {len(violations)} violations")
    return 1 if violations else 0


if __name__ == "__main__":
    sys.exit(main())
