#!/usr/bin/env python3
"""Runs a command and checks its stdout against a JSON schema of docs/schemas/.

usage: check_json_output.py SCHEMA EXIT_STATUS COMMAND [ARG...]

Passes when the command exits with EXIT_STATUS and its whole stdout is one JSON document valid
under SCHEMA (schemas beside it are resolved by file name, as in "$ref": "candidate.schema.json").
Needs Debian's python3-jsonschema (scripts/setup installs it).
"""
import json
import os
import subprocess
import sys

try:
    import jsonschema
except ImportError:
    print("check_json_output.py: needs python3-jsonschema (apt-get install python3-jsonschema)")
    sys.exit(1)


def validator(schema_path):
    folder = os.path.dirname(os.path.abspath(schema_path))
    store = {}
    for name in os.listdir(folder):
        if name.endswith(".schema.json"):
            with open(os.path.join(folder, name)) as f:
                doc = json.load(f)
            store[doc["$id"]] = doc
    with open(schema_path) as f:
        schema = json.load(f)
    resolver = jsonschema.RefResolver(schema["$id"], schema, store=store)
    cls = jsonschema.validators.validator_for(schema)
    cls.check_schema(schema)
    return cls(schema, resolver=resolver)


def main(argv):
    if len(argv) < 4:
        print(__doc__, file=sys.stderr)
        return 2
    schema_path, want, command = argv[1], int(argv[2]), argv[3:]
    run = subprocess.run(command, capture_output=True, text=True, timeout=600)
    if run.returncode != want:
        print(f"exit status {run.returncode}, expected {want}\nstderr:\n{run.stderr}")
        return 1
    try:
        doc = json.loads(run.stdout)
    except ValueError as e:
        print(f"stdout is not one JSON document ({e}):\n{run.stdout[:2000]}")
        return 1
    errors = sorted(validator(schema_path).iter_errors(doc), key=lambda e: list(e.path))
    for e in errors:
        print(f"{'/'.join(str(p) for p in e.path) or '(document)'}: {e.message}")
    print(f"{os.path.basename(schema_path)}: {len(errors)} violation(s)")
    return 1 if errors else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
