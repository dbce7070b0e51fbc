#!/usr/bin/env python3
"""mpuface search against mpuface identify, probe by probe, and its bad inputs.

    search_test.py MPUFACE GALLERY.db DATASET_DIR SCHEMA_DIR WORK_DIR

DATASET_DIR holds the dataset the gallery was enrolled from (manifest.csv and the scans). The
search runs over the manifest's probe rows in batches of 2 (so that the last batch is short);
every line must hold what `identify --json -k 0` reports for the same probe (the same ranks,
subjects, template ids and scores), the summary and the lines must be valid under their schemas,
and a probe that cannot be prepared (a profile) or read must get an error line and exit 12.
Needs Debian's python3-jsonschema, as tests/schemas/check_json_output.py does.
"""
import json
import os
import subprocess
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "schemas"))
from check_json_output import validator  # noqa: E402

EXIT_SOME_FAILED = 12
EXIT_USAGE = 2


def run(binary, *args):
    return subprocess.run([binary, *args], capture_output=True, text=True)


def fail(why):
    sys.exit("search_test: " + why)


def check_usage_errors(binary, db, dataset, work):
    out = os.path.join(work, "usage.jsonl")
    manifest = os.path.join(dataset, "manifest.csv")
    cases = [
        (["--probes", os.path.join(dataset, "cara1_frontal2.ply"), "--manifest", manifest],
         "either as --probes or as --manifest"),
        ([], "either as --probes or as --manifest"),
    ]
    only_gallery = os.path.join(work, "only_gallery.csv")
    with open(manifest) as f:
        rows = f.read().splitlines()
    with open(only_gallery, "w") as f:
        f.write("\n".join([rows[0]] + [r for r in rows[1:] if ",gallery," in r]) + "\n")
    cases.append((["--manifest", only_gallery], "no probe rows"))
    for extra, message in cases:
        r = run(binary, "search", "--gallery", db, "--out", out, *extra)
        if r.returncode != EXIT_USAGE or message not in r.stderr:
            fail(f"search {extra}: exit {r.returncode}, stderr {r.stderr!r}; "
                 f"expected {EXIT_USAGE} and {message!r}")
    if os.path.exists(out) or os.path.exists(out + ".partial"):
        fail("a refused search left a results file")


def main(binary, db, dataset, schemas, work):
    os.makedirs(work, exist_ok=True)
    out = os.path.join(work, "results.jsonl")
    missing = os.path.join(work, "no_such_probe.ply")
    r = run(binary, "search", "--gallery", db, "--manifest", os.path.join(dataset, "manifest.csv"),
            "--out", out, "-k", "0", "--batch", "2", "--json")
    summary_schema = validator(os.path.join(schemas, "cli-search.schema.json"))
    line_schema = validator(os.path.join(schemas, "cli-search-line.schema.json"))
    try:
        summary = json.loads(r.stdout)
    except json.JSONDecodeError:
        fail(f"the summary is not JSON (exit {r.returncode}): {r.stdout!r} {r.stderr!r}")
    summary_schema.validate(summary)
    lines = [json.loads(s) for s in open(out).read().splitlines()]
    for line in lines:
        line_schema.validate(line)
    if os.path.exists(out + ".partial"):
        fail("the .partial file was left behind")
    with open(os.path.join(dataset, "manifest.csv")) as f:
        probe_rows = [row.split(",") for row in f.read().splitlines()[1:] if ",gallery," not in row]
    if [line["probe"] for line in lines] != [row[3] for row in probe_rows]:
        fail("the lines are not the manifest's probe rows in order")
    failed = [line for line in lines if "error" in line]
    if summary["probes"] != len(lines) or summary["failed"] != len(failed):
        fail(f"summary {summary} against {len(lines)} lines, {len(failed)} failed")
    if r.returncode != (EXIT_SOME_FAILED if failed else 0):
        fail(f"exit {r.returncode} with {len(failed)} failed probes")
    searched = [line for line in lines if "error" not in line]
    if len(searched) < 3:
        fail(f"only {len(searched)} probes searched")
    for line in searched:
        if line["manifest"]["subject"] != line["probe"].split("_")[0]:
            fail(f"manifest fields of {line['probe']}: {line['manifest']}")
        ident = run(binary, "identify", "--gallery", db, os.path.join(dataset, line["probe"]),
                    "-k", "0", "--json")
        expect = json.loads(ident.stdout)
        got = line["candidates"]
        if len(got) != len(expect["candidates"]):
            fail(f"{line['probe']}: {len(got)} candidates, identify has {len(expect['candidates'])}")
        for a, b in zip(got, expect["candidates"]):
            for key in ("rank", "subject", "template_id", "iterations"):
                if a[key] != b[key]:
                    fail(f"{line['probe']}: {key} {a[key]} against identify's {b[key]}")
            for key in ("score", "normalised_score", "mse_mm2", "inlier_fraction"):
                if abs(a[key] - b[key]) > 1e-9:
                    fail(f"{line['probe']}: {key} {a[key]} against identify's {b[key]}")
        if line["decision"] != expect["decision"]:
            fail(f"{line['probe']}: decision {line['decision']} against {expect['decision']}")
        if (ident.returncode == 0) != line["decision"]["mate_found"]:
            fail(f"{line['probe']}: identify exit {ident.returncode} against the decision")

    # --probes: a file that is not there gets its error line, the others are searched; -k cuts.
    first = os.path.join(dataset, searched[0]["probe"])
    r = run(binary, "search", "--gallery", db, "--probes", first, missing, "--out", out, "-k", "1")
    lines = [json.loads(s) for s in open(out).read().splitlines()]
    if r.returncode != EXIT_SOME_FAILED or len(lines) != 2:
        fail(f"--probes with a missing file: exit {r.returncode}, {len(lines)} lines")
    if lines[0]["probe"] != first or len(lines[0]["candidates"]) != 1 or "error" in lines[0]:
        fail(f"--probes: first line {lines[0]}")
    if lines[1]["probe"] != missing or "no_such_probe.ply" not in lines[1]["error"]["message"]:
        fail(f"--probes: the missing file's line {lines[1]}")
    if "searched 1 of 2 probes" not in r.stdout:
        fail(f"--probes: the summary {r.stdout!r}")

    check_usage_errors(binary, db, dataset, work)
    print(f"search: {len(searched)} probes equal to identify, {len(failed)} error lines; "
          "--probes, -k and the usage errors as documented")


if __name__ == "__main__":
    if len(sys.argv) != 6:
        sys.exit(__doc__)
    main(*sys.argv[1:])
