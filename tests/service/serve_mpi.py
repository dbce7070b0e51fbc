#!/usr/bin/env python3
"""`mpirun -np R mpuface serve --shards DIR` against one `mpuface serve` over the whole gallery.

    serve_mpi.py --mpuface M --mpirun MPIRUN --gallery G.db --dataset DIR --work WORK

The gallery (3 subjects) is split by `gallery shard` into 1, 2 and 4 parts (uneven; 4 parts have
an empty one). For each split, R = parts ranks (1: no mpirun) serve it, and every probe of the
dataset's manifest, sent one at a time and then all at once (so that they meet in a batch), must
get the very answer of the single server: the same status, candidates (subjects, template ids,
ranks), scores within 1e-6 and decision. On 2 ranks an enroll must be stored in its subject's
shard only (fnv1a64 of the label mod R) and be identified and verified as the single server
does; a delete removes it there, a second delete is 404. SIGTERM to rank 0 ends the job with 0.
Faults: a shard failing its checksum, or as many ranks as shards not, stop the job before it
listens, naming the shard (the folder); a rank that dies ends the whole job.
Exits 77 (skipped) when MPIRUN is not an executable.
"""
import argparse
import concurrent.futures
import csv
import os
import re
import shutil
import signal
import sqlite3
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from service_util import PLY, Server, TestFailure, check, read_bytes, request, run_main  # noqa

SKIPPED = 77
ENV = dict(os.environ, OMP_NUM_THREADS="1", OMP_WAIT_POLICY="passive")


def fnv1a64(text):
    h = 0xcbf29ce484222325
    for b in text.encode():
        h = ((h ^ b) * 0x100000001b3) & 0xffffffffffffffff
    return h


class ShardedServer(Server):
    """`serve --shards` on `ranks` ranks (mpirun unless 1); SIGTERM goes to rank 0 itself."""

    LISTENING = re.compile(r"^mpuface serve: listening on http://([0-9.]+):([0-9]+) \(shards "
                           r".*rank 0 pid ([0-9]+)\)")

    def __init__(self, mpuface, mpirun, shards, ranks, log_path, env=None):
        super().__init__(mpuface, shards, log_path)
        serve = [mpuface, "serve", "--shards", shards, "--listen", "127.0.0.1:0"]
        self.command = serve if ranks == 1 else [
            mpirun, "--allow-run-as-root", "--oversubscribe", "-np", str(ranks), *serve]
        self.env = dict(ENV, **(env or {}))
        self.rank0 = None

    def popen_options(self):
        # Its own session, so that kill() reaches mpirun and every rank.
        return dict(super().popen_options(), env=self.env, start_new_session=True)

    def start(self, timeout_s=180):
        super().start(timeout_s)
        self.rank0 = int(self.match.group(3))
        return self

    def kill(self):
        if self.proc and self.proc.poll() is None:
            os.killpg(self.proc.pid, signal.SIGKILL)
            self.proc.wait()

    def stop(self, timeout_s=90):
        os.kill(self.rank0, signal.SIGTERM)
        try:
            rc = self.proc.wait(timeout=timeout_s)
        except subprocess.TimeoutExpired:
            self.kill()
            raise TestFailure(f"the sharded server did not stop within {timeout_s} s of SIGTERM")
        check(rc == 0, f"the sharded server exited {rc} after SIGTERM\n{self.log_tail()}")


def answer(port, method, path, body):
    status, doc, text = request(port, method, path, body, PLY)
    if doc is None:
        raise TestFailure(f"{method} {path}: not JSON: {text[:200]}")
    for volatile in ("timings_ms", "ms", "batch_probes"):
        doc.pop(volatile, None)
    if "error" in doc:
        doc["error"].pop("request_id", None)
        doc["error"].pop("message", None)  # names the gallery or the shards' folder
    return status, doc


def same(got, want, where):
    """Equal, numbers within 1e-6."""
    if isinstance(want, float) or isinstance(got, float):
        check(isinstance(got, (int, float)) and abs(got - want) <= 1e-6,
              f"{where}: {got} against {want}")
    elif isinstance(want, dict):
        check(isinstance(got, dict) and got.keys() == want.keys(),
              f"{where}: fields {sorted(got) if isinstance(got, dict) else got} against "
              f"{sorted(want)}")
        for key in want:
            same(got[key], want[key], f"{where}.{key}")
    elif isinstance(want, list):
        check(isinstance(got, list) and len(got) == len(want),
              f"{where}: {len(got) if isinstance(got, list) else got} items against {len(want)}")
        for i, (g, w) in enumerate(zip(got, want)):
            same(g, w, f"{where}[{i}]")
    else:
        check(got == want, f"{where}: {got!r} against {want!r}")


def identify_all(port, probes, parallel):
    def one(path):
        return answer(port, "POST", "/v1/identify?k=0", read_bytes(path))
    if not parallel:
        return [one(p) for p in probes]
    with concurrent.futures.ThreadPoolExecutor(len(probes)) as pool:
        return list(pool.map(one, probes))


def shard_names(d):
    return [f for f in sorted(os.listdir(d)) if f.endswith(".db")]


def subjects_of(shard):
    con = sqlite3.connect(shard)
    rows = con.execute("SELECT s.label FROM templates t JOIN subjects s ON s.id = t.subject_id")
    labels = sorted(r[0] for r in rows)
    con.close()
    return labels


def main():
    ap = argparse.ArgumentParser()
    for name in ("mpuface", "mpirun", "gallery", "dataset", "work"):
        ap.add_argument("--" + name, required=True)
    a = ap.parse_args()
    if not (os.path.isfile(a.mpirun) and os.access(a.mpirun, os.X_OK)):
        print(f"skipped: no mpirun ({a.mpirun})")
        sys.exit(SKIPPED)
    shutil.rmtree(a.work, ignore_errors=True)
    os.makedirs(a.work)
    with open(os.path.join(a.dataset, "manifest.csv")) as f:
        probes = [os.path.join(a.dataset, r["path"]) for r in csv.DictReader(f)
                  if r["role"] != "gallery"]
    log = os.path.join(a.work, "serve.log")
    newcomer, new_scan = "mpi.newcomer", os.path.join(a.dataset, "cara1_frontal1.ply")
    verify_scan = read_bytes(os.path.join(a.dataset, "cara1_frontal2.ply"))

    # The single server over a copy of the whole gallery: what every split must answer.
    whole = os.path.join(a.work, "whole.db")
    shutil.copy(a.gallery, whole)
    with Server(a.mpuface, whole, log) as single:
        single.start()
        expected = identify_all(single.port, probes, parallel=False)
        enrolled = answer(single.port, "PUT", f"/v1/subjects/{newcomer}/templates",
                          read_bytes(new_scan))
        check(enrolled[0] == 201, f"the single server's enroll: {enrolled}")
        expected_new = identify_all(single.port, probes[:2], parallel=False)
        expected_verify = answer(single.port, "POST", f"/v1/verify/{newcomer}", verify_scan)
        single.stop()

    def split(parts, source=a.gallery):
        d = os.path.join(a.work, f"parts{parts}")
        r = subprocess.run([a.mpuface, "gallery", "shard", "--gallery", source, "--parts",
                            str(parts), "--out", d], capture_output=True, text=True)
        check(r.returncode == 0, f"gallery shard --parts {parts}: {r.stderr}")
        return d

    def strip_ids(answers):  # template ids of new enrollments differ (each shard's id block)
        for _, doc in answers:
            for c in doc.get("candidates", []):
                if c["subject"] == newcomer:
                    c.pop("template_id")
        return answers

    sizes = {}
    for parts in (1, 2, 4):
        d = split(parts)
        sizes[parts] = [len(subjects_of(os.path.join(d, f))) for f in shard_names(d)]
        with ShardedServer(a.mpuface, a.mpirun, d, parts, log) as s:
            s.start()
            same(identify_all(s.port, probes, parallel=False), expected, f"{parts} ranks, serial")
            same(identify_all(s.port, probes, parallel=True), expected, f"{parts} ranks, at once")
            if parts == 2:
                status, doc = answer(s.port, "PUT", f"/v1/subjects/{newcomer}/templates",
                                     read_bytes(new_scan))
                check(status == 201, f"enroll on 2 ranks: {status} {doc}")
                owner = fnv1a64(newcomer) % parts
                for f in shard_names(d):
                    part = int(f.split(".")[-2].split("-of-")[0])
                    held = newcomer in subjects_of(os.path.join(d, f))
                    check(held == (part == owner),
                          f"{newcomer} {'is' if held else 'is not'} in {f} (its shard: {owner})")
                same(strip_ids(identify_all(s.port, probes[:2], parallel=False)),
                     strip_ids([(st, dict(doc)) for st, doc in expected_new]), "after the enroll")
                got_verify = answer(s.port, "POST", f"/v1/verify/{newcomer}", verify_scan)
                got_verify[1].pop("template_id")
                want_verify = (expected_verify[0], dict(expected_verify[1]))
                want_verify[1].pop("template_id")
                same(got_verify, want_verify, "verify of the new subject")
                status, doc = answer(s.port, "DELETE", f"/v1/subjects/{newcomer}", None)
                check(status == 200 and doc.get("removed_templates") == 1,
                      f"delete on 2 ranks: {status} {doc}")
                status, _ = answer(s.port, "DELETE", f"/v1/subjects/{newcomer}", None)
                check(status == 404, f"a second delete: {status}, expected 404")
                status, doc = answer(s.port, "GET", "/v1/health", None)
                check(doc.get("templates") == 3 and doc.get("subjects") == 3,
                      f"health after the delete: {doc}")
            s.stop()
    check(0 in sizes[4], f"expected an empty shard among 4 parts of 3 subjects, got {sizes[4]}")

    # Faults, each before anything is served or ending the whole job.
    broken = os.path.join(a.work, "broken")
    shutil.copytree(os.path.join(a.work, "parts2"), broken)
    victim = next(os.path.join(broken, f) for f in shard_names(broken)
                  if subjects_of(os.path.join(broken, f)))
    con = sqlite3.connect(victim)
    con.execute("UPDATE templates SET blob = substr(blob, 1, 100) || X'00' || substr(blob, 102) "
                "WHERE id = (SELECT min(id) FROM templates)")
    con.commit()
    con.close()
    for what, shards, ranks, needle in (
            ("a corrupt shard", broken, 2, os.path.basename(victim)),
            ("3 ranks for 2 shards", os.path.join(a.work, "parts2"), 3,
             "serve takes one shard a rank")):
        r = subprocess.run([a.mpirun, "--allow-run-as-root", "--oversubscribe", "-np", str(ranks),
                            a.mpuface, "serve", "--shards", shards, "--listen", "127.0.0.1:0"],
                           capture_output=True, text=True, env=ENV, timeout=300)
        check(r.returncode != 0 and needle in r.stderr and "listening" not in r.stdout,
              f"{what}: exit {r.returncode}, stdout {r.stdout[-300:]!r}, "
              f"stderr {r.stderr[-1500:]!r}")
    with ShardedServer(a.mpuface, a.mpirun, os.path.join(a.work, "parts2"), 2, log,
                       env={"MPUFACE_TEST_EXIT_RANK": "1"}) as s:
        s.start()
        try:
            status, _, _ = request(s.port, "POST", "/v1/identify", read_bytes(probes[0]), PLY,
                                   timeout_s=120)
            check(status != 200, "an identify answered 200 with a dead rank")
        except (OSError, Exception) as e:  # the job ends under it: the connection drops
            if isinstance(e, TestFailure):
                raise
        try:
            rc = s.proc.wait(timeout=120)
        except subprocess.TimeoutExpired:
            raise TestFailure("the job went on serving after a rank died")
        check(rc != 0, "a job with a dead rank exited 0")
    print(f"serve --shards equal to one server for 1, 2 and 4 ranks (subjects a shard: {sizes}); "
          "enroll, verify and delete on their shard; faults end the job")


if __name__ == "__main__":
    run_main(main)
