#!/usr/bin/env python3
"""Fails when a source file includes across the layering of ARCHITECTURE.md.

The build enforces most of it (each library sees only the include roots of
what it links); this check states the rules in one table, covers what an
include root cannot (system headers: no Bullet in the master, no SQLite or
ZeroMQ in the pure core), and names the offending file and line.

  check_layering.py [ROOT]      check the tree at ROOT (default: the repo)
  check_layering.py --self-test check that a forbidden include is caught
"""
import os
import re
import sys
import tempfile

# folder -> project folders its files may include from.
ALLOWED = {
    "common": {"common"},
    "common/os": {"common", "common/os"},
    "proto": {"common", "common/os", "proto"},
    "worker": {"common", "common/os", "proto", "worker"},
    # the query side writes job files (proto/job_file.h) for the worker's replay
    "db": {"common", "common/os", "proto", "db"},
    "master": {"common", "common/os", "proto", "db", "master"},
}
# Files allowed one extra project folder, with the reason.
EXCEPTIONS = set()
# The simulation (ercs_sim) shares worker/ with the serve loop but never
# touches sockets or the wire: files -> project folders and system headers
# they must not include.
SIMULATION_FILES = ("worker/animat_world.", "worker/evaluate.")
SIMULATION_FORBIDDEN = ({"proto"}, [r"^zmq", r"^google/protobuf"])
# folder -> system headers (regex on the include path) its files must not use.
FORBIDDEN_SYSTEM = {
    "common": [r"^zmq", r"^sqlite3", r"^bt", r"^Bullet", r"^LinearMath", r"^google/protobuf", r"^CLI/"],
    "common/os": [r"^zmq", r"^sqlite3", r"^bt", r"^Bullet", r"^LinearMath", r"^google/protobuf"],
    "proto": [r"^sqlite3", r"^bt", r"^Bullet", r"^LinearMath"],
    "worker": [r"^sqlite3"],
    "db": [r"^zmq", r"^bt", r"^Bullet", r"^LinearMath", r"^google/protobuf"],
    "master": [r"^bt", r"^Bullet", r"^LinearMath"],
}
INCLUDE = re.compile(r'^\s*#\s*include\s*([<"])([^>"]+)[>"]')
SOURCE_EXT = (".h", ".cc", ".hpp", ".cpp")


def folder_of(rel):
    """The layering folder of a repo-relative path, or None if unchecked."""
    parts = rel.split("/")
    if len(parts) >= 3 and parts[0] == "common" and parts[1] == "os":
        return "common/os"
    return parts[0] if parts[0] in ALLOWED else None


def check(root):
    errors = []
    for top in ("common", "proto", "worker", "db", "master"):
        for dirpath, _, files in os.walk(os.path.join(root, top)):
            for name in sorted(files):
                if not name.endswith(SOURCE_EXT):
                    continue
                path = os.path.join(dirpath, name)
                rel = os.path.relpath(path, root).replace(os.sep, "/")
                here = folder_of(rel)
                with open(path, encoding="utf-8", errors="replace") as f:
                    for lineno, line in enumerate(f, 1):
                        m = INCLUDE.match(line)
                        if not m:
                            continue
                        kind, target = m.groups()
                        if kind == '"':
                            there = folder_of(target)
                            if there is None and "/" not in target:
                                continue  # a file beside it, e.g. generated code
                            if there is None:
                                errors.append(f"{rel}:{lineno}: includes \"{target}\", which is in no library folder")
                            elif rel.startswith(SIMULATION_FILES) and there in SIMULATION_FORBIDDEN[0]:
                                errors.append(f"{rel}:{lineno}: the simulation must not include {there}/ (\"{target}\")")
                            elif there not in ALLOWED[here] and (rel, there) not in EXCEPTIONS:
                                errors.append(f"{rel}:{lineno}: {here}/ must not include {there}/ (\"{target}\"); "
                                              f"allowed: {', '.join(sorted(ALLOWED[here]))}")
                        else:
                            extra = SIMULATION_FORBIDDEN[1] if rel.startswith(SIMULATION_FILES) else []
                            for pattern in FORBIDDEN_SYSTEM.get(here, []) + extra:
                                if re.search(pattern, target):
                                    errors.append(f"{rel}:{lineno}: {here}/ must not include <{target}>")
    return errors


def self_test():
    with tempfile.TemporaryDirectory() as root:
        for folder in ("common", "master", "worker"):
            os.makedirs(os.path.join(root, folder))
        with open(os.path.join(root, "common", "ok.h"), "w") as f:
            f.write('#include "common/status.h"\n#include <vector>\n')
        with open(os.path.join(root, "master", "bad.cc"), "w") as f:
            f.write('#include "master/broker.h"\n#include "worker/evaluate.h"\n#include <btBulletDynamicsCommon.h>\n')
        with open(os.path.join(root, "worker", "evaluate.cc"), "w") as f:
            f.write('#include "worker/evaluate.h"\n#include <zmq.hpp>\n')
        errors = check(root)
        want = [
            'master/bad.cc:2: master/ must not include worker/ ("worker/evaluate.h"); '
            "allowed: common, common/os, db, master, proto",
            "master/bad.cc:3: master/ must not include <btBulletDynamicsCommon.h>",
            "worker/evaluate.cc:2: worker/ must not include <zmq.hpp>",
        ]
        if sorted(errors) != sorted(want):
            print("self-test failed; got:\n  " + "\n  ".join(errors), file=sys.stderr)
            return 1
    print("self-test: a forbidden include and forbidden system headers are reported")
    return 0


def main(argv):
    if argv[1:] == ["--self-test"]:
        return self_test()
    root = argv[1] if len(argv) > 1 else os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..")
    errors = check(os.path.abspath(root))
    for e in errors:
        print(e, file=sys.stderr)
    if errors:
        print(f"{len(errors)} include(s) cross the layering (ARCHITECTURE.md, 'Layers')", file=sys.stderr)
        return 1
    print("layering: every include follows ARCHITECTURE.md")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
