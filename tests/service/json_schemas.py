#!/usr/bin/python3
"""service.json_schemas: the service's bodies against docs/schemas/ (the vocabulary the CLI's
--json shares, docs/json.md): a 201 enroll, a 200 identify and verify, each with the scan's
quality, and the errors of a bad body, an unknown subject and a scan without landmarks.

usage: json_schemas.py --mpuface BIN --schemas DIR
"""

import argparse
import os
import subprocess
import sys
import tempfile

sys.dont_write_bytecode = True  # no __pycache__ in the source tree
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "schemas"))
from check_json_output import validator  # noqa: E402
from service_util import PLY, Server, TestFailure, check, expect, read_bytes, run_main, synth


def valid(schemas, name, doc, what):
    errors = list(validator(os.path.join(schemas, f"{name}.schema.json")).iter_errors(doc))
    check(not errors, f"{what} against {name}.schema.json: " +
          "; ".join(f"{'/'.join(str(p) for p in e.path)}: {e.message}" for e in errors[:5]))
    print(f"{what}: valid {name}.schema.json")


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--mpuface", required=True)
    parser.add_argument("--schemas", required=True)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory(prefix="mpuface-schemas-") as tmp:
        data = os.path.join(tmp, "data")
        scans = synth(args.mpuface, data, 2, categories="frontal1,frontal2,derecha")
        gallery, log = os.path.join(tmp, "gallery.db"), os.path.join(tmp, "serve.log")
        # cara1 by the command line, cara2 through the service (its enroll body is checked).
        subprocess.run([args.mpuface, "enroll", "--gallery", gallery, "--subject", "cara1",
                        scans[(1, "frontal1")]],
                       check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        with Server(args.mpuface, gallery, log).start() as server:
            try:
                doc = expect(server.port, "PUT", "/v1/subjects/cara2/templates", 201,
                             read_bytes(scans[(2, "frontal1")]), PLY)
                valid(args.schemas, "service-enroll", doc, "PUT /v1/subjects/cara2/templates")
                check(doc["quality"]["landmark_method"] == doc["landmarks"], f"method: {doc}")
                check(doc["quality"]["points"] > 0, f"quality: {doc}")
                doc = expect(server.port, "POST", "/v1/identify?k=2", 200,
                             read_bytes(scans[(2, "frontal2")]), PLY)
                valid(args.schemas, "service-identify", doc, "POST /v1/identify")
                check(doc["candidates"][0]["subject"] == "cara2", f"rank 1: {doc['candidates']}")
                check(doc["ms"] == doc["timings_ms"], "the deprecated 'ms' equals timings_ms")
                check(doc["quality"]["spacing_mm"] > 0, f"quality: {doc['quality']}")
                doc = expect(server.port, "POST", "/v1/verify/cara1", 200,
                             read_bytes(scans[(1, "frontal2")]), PLY)
                valid(args.schemas, "service-verify", doc, "POST /v1/verify/cara1")
                doc = expect(server.port, "POST", "/v1/identify", 400, b"ply\nnot really", PLY)
                valid(args.schemas, "error", doc, "POST /v1/identify with a bad body")
                doc = expect(server.port, "POST", "/v1/verify/nobody", 404,
                             read_bytes(scans[(1, "frontal2")]), PLY)
                valid(args.schemas, "error", doc, "POST /v1/verify/nobody")
                check(doc["error"]["code"] == "not_found", f"code: {doc}")
                doc = expect(server.port, "POST", "/v1/identify", 422,
                             read_bytes(scans[(1, "derecha")]), PLY)
                valid(args.schemas, "error", doc, "POST /v1/identify with a profile")
                check(doc["error"]["code"] == "no_landmarks", f"code: {doc}")
                server.stop()
            except TestFailure as failure:
                raise TestFailure(f"{failure}\n{server.log_tail()}")


if __name__ == "__main__":
    run_main(main)
