#!/usr/bin/env python3
"""The include graph and the header paths against docs/architecture.md.

Each top folder is one layer; a file may include octane headers of its own layer and of the
layers below it only:

    core          <- (nothing)
    models        <- core
    solvers       <- core
    formulations  <- core, models, solvers
    experiments   <- core, models, solvers, formulations

Within solvers/, an adapter of one third-party library (sundials, ipopt, nlopt, sparse, blas)
includes no other adapter, so each can be left out of a build on its own.

Within experiments/, each folder is one role with its own target, and includes only the roles
listed for it (and everything below the layer):

    harness   <- (nothing: the closed loop and experiment files know no dump, sweep or type)
    records   <- harness
    builtin   <- harness, records
    batch     <- harness
    rover     <- harness, builtin
    cli       <- every role

Every public header lives at <folder>/<sub>/include/octane/<folder>/<sub>/<name>.hpp (core,
which has no sub-folders: core/include/octane/core/<name>.hpp), so its include path names the
folder it is in. Prints every violation as FILE[:LINE]: what, and exits 1 when there is one.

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
ROLES = {
    "harness": set(),
    "records": {"harness"},
    "builtin": {"harness", "records"},
    "batch": {"harness"},
    "rover": {"harness", "builtin"},
    "cli": {"harness", "records", "builtin", "batch", "rover"},
}
INCLUDE = re.compile(r'^\s*#\s*include\s*[<"]octane/([a-z_]+)/([a-z_0-9]+)(/)?')
SOURCES = {".hpp", ".cpp", ".h", ".in"}


def check_includes(root: pathlib.Path, violations: list) -> int:
    checked = 0
    for layer, allowed in LAYERS.items():
        for path in sorted((root / layer).rglob("*")):
            if path.suffix not in SOURCES or not path.is_file():
                continue
            checked += 1
            parts = path.relative_to(root / layer).parts
            adapter = parts[0] if layer == "solvers" and parts[0] in ADAPTERS else None
            role = parts[0] if layer == "experiments" else None
            for number, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
                m = INCLUDE.match(line)
                if not m:
                    continue
                target, sub, is_folder = m.group(1), m.group(2), m.group(3)
                where = f"{path.relative_to(root)}:{number}"
                if target not in LAYERS:
                    continue  # octane/testing/... and the like belong to the tests
                if target != layer and target not in allowed:
                    violations.append(f"{where}: {layer}/ includes octane/{target}/ (a layer above)")
                elif adapter is not None and target == "solvers" and sub in ADAPTERS \
                        and sub != adapter:
                    violations.append(f"{where}: solvers/{parts[0]} includes the adapter "
                                      f"solvers/{sub}")
                elif role is not None and target == "experiments" and is_folder:
                    if role not in ROLES:
                        violations.append(f"{where}: experiments/{role} is no role of "
                                          f"docs/architecture.md")
                    elif sub != role and sub not in ROLES[role]:
                        violations.append(f"{where}: experiments/{role} includes "
                                          f"experiments/{sub} (allowed: "
                                          f"{', '.join(sorted(ROLES[role])) or 'none'})")
    return checked


def check_header_paths(root: pathlib.Path, violations: list) -> int:
    checked = 0
    for layer in LAYERS:
        for header in sorted((root / layer).rglob("include/octane/**/*.hpp")):
            checked += 1
            rel = header.relative_to(root).parts
            i = rel.index("include")
            folder = rel[:i]                   # e.g. ("solvers", "qp") or ("core",)
            inside = rel[i + 2:-1]             # the folders below include/octane/
            if tuple(inside) != tuple(folder):
                expected = "/".join(("octane",) + folder)
                violations.append(f"{header.relative_to(root)}: expected under include/"
                                  f"{expected}/ (the header path names its folder)")
    return checked


def main() -> int:
    if len(sys.argv) != 2:
        print(__doc__)
        return 2
    root = pathlib.Path(sys.argv[1])
    violations: list = []
    files = check_includes(root, violations)
    headers = check_header_paths(root, violations)
    for v in violations:
        print(v)
    print(f"check_layers: {files} files, {headers} headers, {len(violations)} violations")
    return 1 if violations else 0


if __name__ == "__main__":
    sys.exit(main())
