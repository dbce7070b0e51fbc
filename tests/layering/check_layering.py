#!/usr/bin/env python3
"""Checks every #include line of the library against its module table (cmake/modules.cmake).

usage: check_layering.py MODULES_TXT SOURCE_DIR     (exit 0: clean, 1: violations, 2: usage)
       check_layering.py --self-test                (plants violations in a temporary tree)

A file in a module's folder may include "X/..." only where X is that module or one of the modules
it depends on, directly or through others (a back-arrow, or a module beside the chain such as
synth or eval, is a violation). The public API headers mpuface/engine.hpp and mpuface/mpuface.h
belong to the api module: only api and what depends on it may include them. The CMake targets
enforce the first rule at compile time for headers reached through the include roots; this test
also sees includes that a unity build or a stale include path would let through, and names them.
"""
import os
import re
import sys
import tempfile

INCLUDE = re.compile(r'^\s*#\s*include\s+"([A-Za-z0-9_]+)/([^"]+)"')
API_HEADERS = {"engine.hpp", "mpuface.h"}
SOURCE_EXT = (".cpp", ".hpp", ".h", ".cc")


def read_table(path):
    table = {}
    with open(path) as f:
        for line in f:
            line = line.strip()
            if not line or line.startswith("#"):
                continue
            parts = line.split(" ")
            name, folder = parts[0], parts[1]
            deps = [d for d in (parts[2].split(",") if len(parts) > 2 else []) if d]
            table[name] = (folder, deps)
    return table


def closure(table, name):
    seen, todo = set(), [name]
    while todo:
        m = todo.pop()
        if m in seen:
            continue
        seen.add(m)
        todo.extend(table[m][1])
    return seen


def check(table, source_dir):
    problems = []
    for name, (folder, _) in table.items():
        allowed = closure(table, name)
        root = os.path.join(source_dir, folder)
        if not os.path.isdir(root):
            problems.append(f"{folder}: the folder of module {name} does not exist")
            continue
        for dirpath, _, files in os.walk(root):
            for fn in sorted(files):
                if not fn.endswith(SOURCE_EXT):
                    continue
                path = os.path.join(dirpath, fn)
                rel = os.path.relpath(path, source_dir)
                with open(path, errors="replace") as f:
                    for lineno, line in enumerate(f, 1):
                        m = INCLUDE.match(line)
                        if not m:
                            continue
                        target, header = m.group(1), m.group(2)
                        if target == "mpuface":
                            if header in API_HEADERS and "api" not in allowed:
                                problems.append(f"{rel}:{lineno}: module {name} includes the public "
                                                f"API header mpuface/{header} (api depends on it)")
                        elif target in table and target not in allowed:
                            why = ("a back-arrow: " + target + " depends on " + name
                                   if name in closure(table, target) else
                                   target + " is not among its dependencies")
                            problems.append(f"{rel}:{lineno}: module {name} includes "
                                            f"{target}/{header} ({why})")
    return problems


def self_test():
    table_text = "# test\ncore a/core \nio a/io core\ngeo a/geo io\nside a/side io\n"
    cases = {
        "a/geo/ok.cpp": '#include "io/x.hpp"\n#include "core/y.hpp"\n#include "geo/z.hpp"\n',
        "a/io/back.cpp": '#include "geo/z.hpp"\n',
        "a/geo/beside.hpp": '#include "side/s.hpp"\n',
        "a/core/api.cpp": '#include "mpuface/engine.hpp"\n#include "mpuface/scan.hpp"\n',
    }
    with tempfile.TemporaryDirectory() as tmp:
        for rel, text in cases.items():
            os.makedirs(os.path.dirname(os.path.join(tmp, rel)), exist_ok=True)
            with open(os.path.join(tmp, rel), "w") as f:
                f.write(text)
        os.makedirs(os.path.join(tmp, "a/side"), exist_ok=True)
        table_path = os.path.join(tmp, "modules.txt")
        with open(table_path, "w") as f:
            f.write(table_text)
        problems = check(read_table(table_path), tmp)
    want = ["a/io/back.cpp:1: module io includes geo/z.hpp (a back-arrow",
            "a/geo/beside.hpp:1: module geo includes side/s.hpp (side is not among",
            "a/core/api.cpp:1: module core includes the public API header mpuface/engine.hpp"]
    ok = len(problems) == len(want) and all(any(p.startswith(w) for p in problems) for w in want)
    for p in problems:
        print("planted:", p)
    print("self-test:", "pass" if ok else "FAIL (expected exactly the three planted violations)")
    return 0 if ok else 1


def main(argv):
    if len(argv) == 2 and argv[1] == "--self-test":
        return self_test()
    if len(argv) != 3:
        print(__doc__, file=sys.stderr)
        return 2
    table = read_table(argv[1])
    problems = check(table, argv[2])
    for p in problems:
        print(p)
    print(f"layering: {len(table)} modules, {len(problems)} violation(s)")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
