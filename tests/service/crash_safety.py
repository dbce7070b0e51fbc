#!/usr/bin/python3
"""service.crash_safety: SIGKILL `mpuface serve` in the middle of a stream of
enrollments, at different points of the in-flight one, restart it on the same gallery, and check
that every enrollment that was acknowledged (201) is there with its template id, that at most the
in-flight one was added besides, that the restarted server sees the same gallery (health, verify
of each subject, identify), and that `mpuface gallery check` passes after every kill.

usage: crash_safety.py --mpuface BIN
"""

import argparse
import itertools
import os
import sys
import tempfile
import threading
import time

sys.dont_write_bytecode = True  # no __pycache__ in the source tree
from service_util import (PLY, Server, TestFailure, check, expect, gallery_check, gallery_state,
                          read_bytes, request, run_main, synth)

# (enrollments acknowledged before the kill, seconds into the next enrollment when it comes): an
# enrollment takes ~1 s on 2 cores, so the kills fall early, midway and late in the in-flight one.
KILL_PLAN = [(2, 0.05), (1, 0.45), (2, 0.85)]
SUBJECTS = 4


class EnrollStream:
    """Sends PUTs one after another from a thread until the connection fails (the kill)."""

    def __init__(self, port, items):
        self.port, self.items = port, items
        self.lock = threading.Lock()
        self.acked = []  # (subject, template id) in order
        self.in_flight = None  # (subject, monotonic start) of the request being sent
        self.started = threading.Condition(self.lock)
        self.failure = None
        self.thread = threading.Thread(target=self._run, daemon=True)

    def _run(self):
        for subject, path in self.items:
            with self.lock:
                self.in_flight = (subject, time.monotonic())
                self.started.notify_all()
            try:
                status, doc, text = request(self.port, "PUT", f"/v1/subjects/{subject}/templates",
                                            read_bytes(path), PLY)
            except OSError:
                return  # the server was killed while this one was in flight
            with self.lock:
                if status != 201 or doc.get("subject") != subject:
                    self.failure = f"PUT {subject} ({path}): {status} {text[:300]}"
                    return
                self.acked.append((subject, int(doc["template_id"])))
                self.in_flight = None

    def wait_and_kill(self, server, acks, delay_s, timeout_s=120):
        """Kills the server `delay_s` into the enrollment that follows the `acks`-th ack; returns
        the subject whose enrollment was in flight then (None when it had just been acked)."""
        deadline = time.monotonic() + timeout_s
        with self.lock:
            target = len(self.acked) + acks
            while not (len(self.acked) >= target and self.in_flight) and not self.failure:
                check(time.monotonic() < deadline, f"no {target} acknowledged enrollments in time")
                self.started.wait(timeout=1)
            check(not self.failure, self.failure or "")
            started = self.in_flight[1]
        time.sleep(max(0.0, started + delay_s - time.monotonic()))
        server.kill()
        self.thread.join(timeout=60)
        check(not self.thread.is_alive(), "the enrollment stream did not end after the kill")
        check(not self.failure, self.failure or "")
        return self.in_flight[0] if self.in_flight else None


def check_gallery_file(mpuface, gallery, acked, in_flight):
    """Every acked template is in the file; the only others are in-flight ones (one a kill)."""
    gallery_check(mpuface, gallery)
    state = gallery_state(mpuface, gallery)
    stored = {(s, t) for s, ids in state.items() for t in ids}
    missing = set(acked) - stored
    check(not missing, f"acknowledged enrollments missing after the kill: {sorted(missing)}")
    extra = stored - set(acked)
    check(len(extra) <= len(in_flight) and {s for s, _ in extra} <= set(in_flight),
          f"templates that were never acknowledged: {sorted(extra)} (in flight at the kills: "
          f"{in_flight})")
    return state


def check_server_sees(port, state, probes):
    health = expect(port, "GET", "/v1/health", 200)
    templates = sum(len(ids) for ids in state.values())
    check(health["subjects"] == len(state) and health["templates"] == templates,
          f"restarted server: health {health}, the file holds {len(state)} subjects, "
          f"{templates} templates")
    for subject, path in probes.items():
        if subject not in state:
            continue
        doc = expect(port, "POST", f"/v1/verify/{subject}", 200, read_bytes(path), PLY)
        check(doc["template_id"] in state[subject],
              f"verify {subject}: template {doc['template_id']} is not one of {state[subject]}")
    doc = expect(port, "POST", "/v1/identify?k=0", 200, read_bytes(next(iter(probes.values()))),
                 PLY)
    ranked = {c["subject"] for c in doc["candidates"]}
    check(ranked == set(state), f"identify k=0 ranks {sorted(ranked)}, gallery {sorted(state)}")


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--mpuface", required=True)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory(prefix="mpuface-crash-") as tmp:
        scans = synth(args.mpuface, os.path.join(tmp, "data"), SUBJECTS)
        gallery, log = os.path.join(tmp, "gallery.db"), os.path.join(tmp, "serve.log")
        # Two templates a subject (frontal1, then frontal2), subjects interleaved.
        items = itertools.cycle([(f"cara{n}", scans[(n, c)]) for c in ("frontal1", "frontal2")
                                 for n in range(1, SUBJECTS + 1)])
        probes = {f"cara{n}": scans[(n, "frontal2")] for n in range(1, SUBJECTS + 1)}
        acked, in_flight = [], []
        try:
            for round_no, (acks, delay_s) in enumerate(KILL_PLAN):
                with Server(args.mpuface, gallery, log).start() as server:
                    stream = EnrollStream(server.port, items)
                    stream.thread.start()
                    killed = stream.wait_and_kill(server, acks, delay_s)
                acked += stream.acked
                in_flight += [killed] if killed else []
                state = check_gallery_file(args.mpuface, gallery, acked, in_flight)
                print(f"kill {round_no + 1}: {delay_s} s into enrolling {killed or 'nothing'}; "
                      f"{len(acked)} acknowledged, the file holds "
                      f"{sum(map(len, state.values()))} templates: ok")
            with Server(args.mpuface, gallery, log).start() as server:
                check_server_sees(server.port, state, probes)
                server.stop()
            gallery_check(args.mpuface, gallery)
        except TestFailure as failure:
            raise TestFailure(f"{failure}\n{Server(None, None, log).log_tail()}")


if __name__ == "__main__":
    run_main(main)
