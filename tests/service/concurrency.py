#!/usr/bin/python3
"""service.concurrency: concurrent enroll, remove and identify against one
`mpuface serve` for a while, then the results checked against a serial replay.

- Stable subjects (enrolled first, never removed) are in every identify answer.
- Churn threads each own two subjects and enroll / remove them in a seeded random order; each
  acknowledged change is visible to the identify the thread sends right after it (the Engine's
  promise: a call that starts after enroll() / remove() returned sees the change).
- Identify threads send probes back to back (k=0: every subject ranked).
- No 5xx and no 4xx except the 404 of removing a subject that is not there.
- (a) The final gallery file holds exactly the subjects and template ids that each churn thread's
  acknowledged sequence implies (one thread a subject, so its order is the true order).
- (b) Scores are deterministic per (probe, template): every score a stable template got under load
  equals (|diff| < 1e-4) the one a serial identify against the final gallery gives. The gallery
  stays under 32 templates, below the cascade's rerank size, so no score depends on its size.

usage: concurrency.py --mpuface BIN [--duration-s 30] [--churn-threads 3] [--identify-threads 2]
"""

import argparse
import collections
import os
import random
import sys
import tempfile
import threading
import time

sys.dont_write_bytecode = True  # no __pycache__ in the source tree
from service_util import (PLY, Server, TestFailure, check, expect, gallery_check, gallery_state,
                          read_bytes, request, run_main, synth)

STABLE = 3  # subjects cara1..cara3, frontal1 templates
TOLERANCE = 1e-4


class Shared:
    def __init__(self, port, duration_s, probes):
        self.port, self.probes = port, probes  # probes: {name: body}
        self.deadline = time.monotonic() + duration_s
        self.lock = threading.Lock()
        self.failures = []
        self.scores = collections.defaultdict(list)  # (probe, template id) -> scores under load
        self.counts = collections.Counter()  # "identify 200", "enroll 201", ...
        self.batch_sizes = collections.Counter()

    def running(self):
        with self.lock:
            return time.monotonic() < self.deadline and len(self.failures) < 10

    def fail(self, message):
        with self.lock:
            self.failures.append(message)

    def identify(self, probe, stable_ids, who):
        """POST /v1/identify?k=0; records the stable templates' scores; the ranked subjects."""
        status, doc, text = request(self.port, "POST", "/v1/identify?k=0", self.probes[probe], PLY)
        with self.lock:
            self.counts[f"identify {status}"] += 1
        if status != 200:
            self.fail(f"{who}: identify {probe}: {status} {text[:300]}")
            return None
        ranked = {c["subject"]: c for c in doc["candidates"]}
        with self.lock:
            self.batch_sizes[doc["batch_probes"]] += 1
            for subject, template_id in stable_ids.items():
                if subject not in ranked:
                    self.failures.append(f"{who}: identify {probe} lost stable {subject}")
                elif ranked[subject]["template_id"] != template_id:
                    self.failures.append(f"{who}: identify {probe}: {subject} template "
                                         f"{ranked[subject]['template_id']}, not {template_id}")
                else:
                    self.scores[(probe, template_id)].append(ranked[subject]["score"])
        return ranked


def churn(shared, index, scans, stable_ids, expected):
    """Enrolls / removes this thread's two subjects; checks each change with an identify."""
    who = f"churn {index}"
    rng = random.Random(100 + index)
    own = {f"churn{index}-{x}": [] for x in "ab"}  # subject -> acknowledged template ids
    bodies = [read_bytes(p) for p in scans]
    probe = f"churn{index}"
    while shared.running():
        subject = rng.choice(sorted(own))
        templates = own[subject]
        if not templates and rng.random() < 0.15:
            action, want = "DELETE", 404  # removing a subject that is not there
        elif not templates or (len(templates) < 2 and rng.random() < 0.5):
            action, want = "PUT", 201
        else:
            action, want = "DELETE", 200
        path = f"/v1/subjects/{subject}" + ("/templates" if action == "PUT" else "")
        body = rng.choice(bodies) if action == "PUT" else None
        status, doc, text = request(shared.port, action, path, body, PLY if body else None)
        with shared.lock:
            shared.counts[f"{action} {status}"] += 1
        if status != want:
            shared.fail(f"{who}: {action} {path}: {status}, expected {want}: {text[:300]}")
            break
        if want == 404 and (doc or {}).get("error", {}).get("code") != "not_found":
            shared.fail(f"{who}: DELETE {path}: 404 without error code not_found: {text[:300]}")
        if want == 201:
            templates.append(int(doc["template_id"]))
        elif want == 200:
            if doc["removed_templates"] != len(templates):
                shared.fail(f"{who}: removed {doc['removed_templates']} templates of {subject}, "
                            f"enrolled {len(templates)}")
            templates.clear()
        ranked = shared.identify(probe, stable_ids, who)
        if ranked is None:
            break
        for s, ids in own.items():
            if bool(ids) != (s in ranked):
                shared.fail(f"{who}: after {action} {path} returned, identify "
                            f"{'lacks' if ids else 'still ranks'} {s}")
    with shared.lock:
        expected.update({s: sorted(ids) for s, ids in own.items() if ids})


def guarded(shared, target, *args):
    """Runs a thread's loop; a connection failure (a crashed server) becomes a test failure."""
    try:
        target(shared, *args)
    except Exception as error:  # noqa: BLE001 - any error in a client thread fails the test
        shared.fail(f"{target.__name__}: {type(error).__name__}: {error}")


def identify_loop(shared, index, stable_ids):
    rng = random.Random(200 + index)
    names = sorted(shared.probes)
    while shared.running():
        if shared.identify(rng.choice(names), stable_ids, f"identify {index}") is None:
            break


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--mpuface", required=True)
    parser.add_argument("--duration-s", type=float, default=30)
    parser.add_argument("--churn-threads", type=int, default=3)
    parser.add_argument("--identify-threads", type=int, default=2)
    args = parser.parse_args()
    # Stable templates + two subjects a churn thread with at most two templates each.
    check(STABLE + 4 * args.churn_threads < 32, "too many churn threads: the gallery would reach "
          "the cascade's 32 templates, where scores depend on the gallery")
    with tempfile.TemporaryDirectory(prefix="mpuface-concurrency-") as tmp:
        scans = synth(args.mpuface, os.path.join(tmp, "data"), STABLE + args.churn_threads)
        gallery, log = os.path.join(tmp, "gallery.db"), os.path.join(tmp, "serve.log")
        probes = {f"cara{n}": read_bytes(scans[(n, "frontal2")]) for n in range(1, STABLE + 1)}
        for i in range(args.churn_threads):
            probes[f"churn{i}"] = read_bytes(scans[(STABLE + 1 + i, "frontal2")])
        with Server(args.mpuface, gallery, log).start() as server:
            try:
                stable_ids = {}
                for n in range(1, STABLE + 1):
                    doc = expect(server.port, "PUT", f"/v1/subjects/cara{n}/templates", 201,
                                 read_bytes(scans[(n, "frontal1")]), PLY)
                    stable_ids[f"cara{n}"] = int(doc["template_id"])
                shared = Shared(server.port, args.duration_s, probes)
                expected = dict((s, [t]) for s, t in stable_ids.items())
                own_scans = [[scans[(STABLE + 1 + i, c)] for c in ("frontal1", "frontal2")]
                             for i in range(args.churn_threads)]
                threads = [threading.Thread(target=guarded, args=(
                    shared, churn, i, own_scans[i], stable_ids, expected))
                    for i in range(args.churn_threads)]
                threads += [threading.Thread(target=guarded,
                                             args=(shared, identify_loop, i, stable_ids))
                            for i in range(args.identify_threads)]
                for t in threads:
                    t.start()
                for t in threads:
                    t.join()
                print("under load:", dict(sorted(shared.counts.items())),
                      "batch sizes:", dict(sorted(shared.batch_sizes.items())))
                check(not shared.failures, "\n".join(shared.failures))
                check(shared.counts["PUT 201"] > 0 and shared.counts["DELETE 200"] > 0,
                      f"the churn did not both enroll and remove: {dict(shared.counts)}")

                # (b) the serial replay: each probe once, alone, against the final gallery.
                compared = 0
                for probe, body in probes.items():
                    doc = expect(server.port, "POST", "/v1/identify?k=0", 200, body, PLY)
                    serial = {c["template_id"]: c["score"] for c in doc["candidates"]}
                    for template_id in stable_ids.values():
                        for score in shared.scores[(probe, template_id)]:
                            check(abs(score - serial[template_id]) < TOLERANCE,
                                  f"probe {probe}, template {template_id}: score {score} under "
                                  f"load, {serial[template_id]} serially")
                            compared += 1
                check(compared > 0, "no identify scores were recorded under load")
                print(f"scores: {compared} under load equal the serial replay's")
                health = expect(server.port, "GET", "/v1/health", 200)
                server.stop()
            except TestFailure as failure:
                raise TestFailure(f"{failure}\n{server.log_tail()}")

        # (a) the final file against the acknowledged sequences.
        state = gallery_state(args.mpuface, gallery)
        check(state == expected, f"final gallery {state}\nexpected from the acknowledged "
              f"enroll/remove sequences {expected}")
        check(health["subjects"] == len(state) and
              health["templates"] == sum(map(len, state.values())),
              f"health {health} disagrees with the file {state}")
        gallery_check(args.mpuface, gallery)
        print(f"final gallery: {len(state)} subjects, {sum(map(len, state.values()))} templates, "
              "as the acknowledged sequences imply")


if __name__ == "__main__":
    run_main(main)
