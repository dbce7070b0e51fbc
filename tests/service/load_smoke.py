#!/usr/bin/python3
"""service.load_smoke: mpuface_load, a separate client process, against `mpuface serve`
on a 5-subject gallery: identify at 1 and 4 connections for a few seconds each and health at 2,
no failed request, and the server's memory bounded (RSS after < 2 x RSS before + 200 MB).

usage: load_smoke.py --mpuface BIN --load BIN [--duration-s 3]
"""

import argparse
import json
import os
import subprocess
import sys
import tempfile

sys.dont_write_bytecode = True  # no __pycache__ in the source tree
from service_util import Server, TestFailure, check, run_main, synth

SUBJECTS = 5


def run_load(load, port, pid, *args):
    command = [load, "--url", f"http://127.0.0.1:{port}", "--server-pid", str(pid), "--json",
               *args]
    result = subprocess.run(command, capture_output=True, text=True, timeout=300)
    check(result.returncode == 0, f"{' '.join(command)}: exit {result.returncode}\n"
          f"{result.stdout[-2000:]}{result.stderr[-2000:]}")
    return json.loads(result.stdout)["runs"]


def check_runs(runs, endpoint):
    for run in runs:
        check(run["requests"] > 0 and run["error_count"] == 0,
              f"{endpoint} at {run['connections']} connections: {run}")
        rss = run["server_rss_kb"]
        check(0 < rss["after"] < 2 * rss["before"] + 200 * 1024,
              f"{endpoint} at {run['connections']} connections: server RSS {rss['before']} kB "
              f"-> {rss['after']} kB")
        print(f"{endpoint} x{run['connections']}: {run['requests']} requests, "
              f"{run['requests_per_s']:.2f}/s, p50 {run['latency_ms']['p50']:.0f} ms, "
              f"p99 {run['latency_ms']['p99']:.0f} ms, RSS {rss['before'] // 1024} -> "
              f"{rss['after'] // 1024} MB")


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--mpuface", required=True)
    parser.add_argument("--load", required=True)
    parser.add_argument("--duration-s", type=float, default=3)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory(prefix="mpuface-load-") as tmp:
        data = os.path.join(tmp, "data")
        scans = synth(args.mpuface, data, SUBJECTS)
        gallery, log = os.path.join(tmp, "gallery.db"), os.path.join(tmp, "serve.log")
        # The manifest's gallery rows: the frontal1 scan of each subject.
        subprocess.run([args.mpuface, "enroll", "--gallery", gallery, "--manifest",
                        os.path.join(data, "manifest.csv")], check=True,
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        with Server(args.mpuface, gallery, log).start() as server:
            try:
                runs = run_load(args.load, server.port, server.pid, "--endpoint", "identify",
                                "--scan", scans[(2, "frontal2")], "--connections", "1,4",
                                "--duration-s", str(args.duration_s))
                check_runs(runs, "identify")
                check_runs(run_load(args.load, server.port, server.pid, "--endpoint", "health",
                                    "--connections", "2", "--requests", "100"), "health")
                server.stop()
            except TestFailure as failure:
                raise TestFailure(f"{failure}\n{server.log_tail()}")


if __name__ == "__main__":
    run_main(main)
