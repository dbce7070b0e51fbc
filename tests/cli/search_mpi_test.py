#!/usr/bin/env python3
"""Sharded search under mpirun against one process over the whole gallery, and its faults.

    search_mpi_test.py MPUFACE MPIRUN GALLERY.db DATASET_DIR WORK_DIR

The gallery is split by `gallery shard` into 1, 2, 3 and 4 parts (with 3 subjects some parts are
empty, the others uneven); `mpirun -np R mpuface search --shards DIR` for R = 1..4 (fewer, as many
and more ranks than shards) must write the
very lines that `mpuface search --gallery` writes (timings aside), also after a merge and a
re-shard into another number of parts (subjects move between shards). `gallery merge` must give
back the gallery's subjects and template ids. A shard that fails its checksum, and a rank that
dies (MPUFACE_TEST_EXIT_RANK), must end the job non-zero without a results file.
Exits 77 (skipped) when MPIRUN is not an executable.
"""
import json
import os
import shutil
import sqlite3
import subprocess
import sys

SKIPPED = 77


def fail(why):
    sys.exit("search_mpi_test: " + why)


def run(cmd, env=None):
    e = dict(os.environ, OMP_NUM_THREADS="1", OMP_WAIT_POLICY="passive")
    e.update(env or {})
    return subprocess.run(cmd, capture_output=True, text=True, env=e, timeout=600)


def lines(path):
    out = []
    for s in open(path).read().splitlines():
        d = json.loads(s)
        d.pop("timings_ms", None)
        out.append(d)
    return out


def main(binary, mpirun, db, dataset, work):
    if not (os.path.isfile(mpirun) and os.access(mpirun, os.X_OK)):
        print(f"skipped: no mpirun ({mpirun})")
        sys.exit(SKIPPED)
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    manifest = os.path.join(dataset, "manifest.csv")
    mpi = [mpirun, "--allow-run-as-root", "--oversubscribe"]
    search = ["search", "--manifest", manifest, "--batch", "3", "-k", "0"]

    ref = os.path.join(work, "whole.jsonl")
    r = run([binary, *search, "--gallery", db, "--out", ref])
    if r.returncode not in (0, 12):
        fail(f"search --gallery: exit {r.returncode}: {r.stderr}")
    expect = lines(ref)

    def sharded(parts, source=db):
        d = os.path.join(work, f"parts{parts}")
        shutil.rmtree(d, ignore_errors=True)
        r = run([binary, "gallery", "shard", "--gallery", source, "--parts", str(parts), "--out", d,
                 "--json"])
        if r.returncode != 0:
            fail(f"gallery shard --parts {parts}: {r.stderr}")
        return d, json.loads(r.stdout)

    def check_ranks(d, ranks, what):
        out = os.path.join(work, f"{what}.{ranks}.jsonl")
        r = run([*mpi, "-np", str(ranks), binary, *search, "--shards", d, "--out", out])
        if r.returncode not in (0, 12):
            fail(f"{what}, {ranks} ranks: exit {r.returncode}: {r.stderr[-2000:]}")
        got = lines(out)
        if got != expect:
            bad = next(i for i, (a, b) in enumerate(zip(got, expect)) if a != b) if len(got) == len(
                expect) else -1
            fail(f"{what}, {ranks} ranks: the lines differ from one process over the whole "
                 f"gallery (first at line {bad})")

    sizes = {}
    # Ranks for each split: fewer, as many and more ranks than shards (a rank may hold none).
    for parts, rank_counts in ((1, (1, 2)), (2, (2,)), (3, (1, 2, 3, 4)), (4, (2, 4))):
        d, report = sharded(parts)
        sizes[parts] = [s["templates"] for s in report["shards"]]
        for ranks in rank_counts:
            check_ranks(d, ranks, f"{parts} parts")
    if 0 not in sizes[4]:
        fail(f"expected an empty shard among 4 parts of 3 subjects, got {sizes[4]}")

    # Merge, then re-shard the merge into another number of parts.
    merged = os.path.join(work, "merged.db")
    r = run([binary, "gallery", "merge", "--out", merged, "--shards", os.path.join(work, "parts3")])
    if r.returncode != 0:
        fail(f"gallery merge: {r.stderr}")
    def listing(g):
        con = sqlite3.connect(g)
        rows = con.execute("SELECT t.id, s.label, t.checksum FROM templates t "
                           "JOIN subjects s ON s.id = t.subject_id ORDER BY t.id").fetchall()
        con.close()
        return rows

    if listing(merged) != listing(db):
        fail("the merged gallery's templates (ids, subjects, checksums) differ from the gallery's")
    d, _ = sharded(2, merged)
    check_ranks(d, 2, "re-shard")

    # Faults: a shard failing its checksum, a rank that dies.
    broken = os.path.join(work, "broken")
    shutil.copytree(os.path.join(work, "parts2"), broken)
    victim = next(os.path.join(broken, f) for f in sorted(os.listdir(broken))
                  if sqlite3.connect(os.path.join(broken, f)).execute(
                      "SELECT count(*) FROM templates").fetchone()[0] > 0)
    con = sqlite3.connect(victim)
    con.execute("UPDATE templates SET blob = substr(blob, 1, 100) || X'00' || substr(blob, 102) "
                "WHERE id = (SELECT min(id) FROM templates)")
    con.commit()
    con.close()
    out = os.path.join(work, "broken.jsonl")
    r = run([*mpi, "-np", "2", binary, *search, "--shards", broken, "--out", out])
    if r.returncode == 0 or "checksum" not in r.stderr or os.path.basename(victim) not in r.stderr:
        fail(f"a corrupt shard: exit {r.returncode}, stderr {r.stderr[-1500:]!r}")
    if os.path.exists(out) or os.path.exists(out + ".partial"):
        fail("a corrupt shard left a results file")
    out = os.path.join(work, "killed.jsonl")
    r = run([*mpi, "-np", "2", binary, *search, "--shards", os.path.join(work, "parts2"), "--out",
             out], env={"MPUFACE_TEST_EXIT_RANK": "1"})
    if r.returncode == 0 or os.path.exists(out):
        fail(f"a dead rank: exit {r.returncode}, results file {os.path.exists(out)}")
    print(f"sharded search equal to one process for 1-4 parts on 1-4 ranks (shard sizes {sizes}), "
          "after merge and re-shard; a corrupt shard and a dead rank end the job non-zero")


if __name__ == "__main__":
    if len(sys.argv) != 6:
        sys.exit(__doc__)
    main(*sys.argv[1:])
