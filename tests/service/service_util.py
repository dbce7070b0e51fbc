"""Shared helpers of the `mpuface serve` reliability tests, standard library only.

A synthetic dataset from `mpuface synth`, a server child process that reads its port from the
first stdout line and dies with the test (PR_SET_PDEATHSIG, so a CTest timeout leaves no server
behind), a one-request-a-connection HTTP client (no keep-alive: after a SIGKILL or a server-side
keep-alive close there is never doubt whether a request reached the server), and the CLI's view of
the gallery file.
"""

import ctypes
import http.client
import json
import os
import re
import select
import signal
import subprocess
import sys
import time

PLY = "application/ply"


class TestFailure(Exception):
    pass


def check(condition, message):
    if not condition:
        raise TestFailure(message)


def synth(mpuface, out_dir, subjects, seed=3, categories="frontal1,frontal2"):
    """Writes a GavabDB-named PLY dataset; returns {(subject number, category): file path}."""
    subprocess.run([mpuface, "synth", "--subjects", str(subjects), "--seed", str(seed),
                    "--format", "ply", "--categories", categories, "--out", out_dir],
                   check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    scans = {}
    for n in range(1, subjects + 1):
        for category in categories.split(","):
            path = os.path.join(out_dir, f"cara{n}_{category}.ply")
            check(os.path.isfile(path), f"mpuface synth did not write {path}")
            scans[(n, category)] = path
    return scans


def read_bytes(path):
    with open(path, "rb") as f:
        return f.read()


def _die_with_parent():
    # Linux: the kernel sends SIGKILL to the server when the test process ends, however it ends.
    libc = ctypes.CDLL(None, use_errno=True)
    PR_SET_PDEATHSIG = 1
    libc.prctl(PR_SET_PDEATHSIG, signal.SIGKILL)


class Server:
    """One `mpuface serve --listen 127.0.0.1:0` on a gallery; stderr (the spdlog lines) to a log."""

    LISTENING = re.compile(r"^mpuface serve: listening on http://([0-9.]+):([0-9]+) \(gallery ")

    def __init__(self, mpuface, gallery, log_path, extra_args=()):
        self.command = [mpuface, "serve", "--gallery", gallery, "--create",
                        "--listen", "127.0.0.1:0", *extra_args]
        self.log_path = log_path
        self.proc = None
        self.port = None

    def popen_options(self):
        """How the child is started (a subclass may add an environment or a session)."""
        return {"preexec_fn": _die_with_parent}

    def start(self, timeout_s=90):
        log = open(self.log_path, "ab")
        self.proc = subprocess.Popen(self.command, stdout=subprocess.PIPE, stderr=log,
                                     **self.popen_options())
        log.close()
        ready, _, _ = select.select([self.proc.stdout], [], [], timeout_s)
        line = self.proc.stdout.readline().decode(errors="replace") if ready else ""
        match = self.LISTENING.match(line)
        if not match:
            self.kill()
            raise TestFailure(f"server did not start ({' '.join(self.command)}): first stdout "
                              f"line {line!r}\n{self.log_tail()}")
        self.port = int(match.group(2))
        self.match = match  # the listening line, for what a subclass reads from it
        return self

    @property
    def pid(self):
        return self.proc.pid

    def kill(self):
        if self.proc and self.proc.poll() is None:
            self.proc.send_signal(signal.SIGKILL)
            self.proc.wait()

    def stop(self, timeout_s=60):
        """Graceful stop (SIGTERM); the contract says in-flight requests finish and exit is 0."""
        self.proc.send_signal(signal.SIGTERM)
        try:
            rc = self.proc.wait(timeout=timeout_s)
        except subprocess.TimeoutExpired:
            self.kill()
            raise TestFailure(f"server did not stop within {timeout_s} s of SIGTERM")
        check(rc == 0, f"server exited with {rc} after SIGTERM, expected 0\n{self.log_tail()}")

    def log_tail(self, lines=30):
        try:
            with open(self.log_path, errors="replace") as f:
                return "server log (last lines):\n" + "".join(f.readlines()[-lines:])
        except OSError:
            return "(no server log)"

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.kill()


def request(port, method, path, body=None, content_type=None, timeout_s=120):
    """One request on a fresh connection: (status, parsed JSON or None, raw text).
    Raises OSError / http.client.HTTPException when the connection fails."""
    conn = http.client.HTTPConnection("127.0.0.1", port, timeout=timeout_s)
    try:
        headers = {"Connection": "close"}
        if content_type:
            headers["Content-Type"] = content_type
        conn.request(method, path, body=body, headers=headers)
        response = conn.getresponse()
        text = response.read().decode(errors="replace")
    finally:
        conn.close()
    try:
        doc = json.loads(text)
    except ValueError:
        doc = None
    return response.status, doc, text


def expect(port, method, path, status, body=None, content_type=None):
    """The request's JSON when it answers `status`, else a TestFailure naming what came back."""
    got, doc, text = request(port, method, path, body, content_type)
    check(got == status, f"{method} {path}: status {got}, expected {status}: {text[:300]}")
    return doc


def gallery_state(mpuface, gallery):
    """{subject label: sorted template ids}, from `mpuface gallery list` (the file itself)."""
    def run(*extra):
        out = subprocess.run([mpuface, "gallery", "list", "--gallery", gallery, "--json", *extra],
                             check=True, capture_output=True, text=True).stdout
        return json.loads(out)
    state = {}
    for subject in run()["subjects"]:
        rows = run("--subject", subject["label"])["template_rows"]
        state[subject["label"]] = sorted(row["id"] for row in rows)
        check(len(rows) == subject["templates"],
              f"gallery list: subject {subject['label']} says {subject['templates']} templates, "
              f"lists {len(rows)}")
    return state


def gallery_check(mpuface, gallery):
    result = subprocess.run([mpuface, "gallery", "check", "--gallery", gallery],
                            capture_output=True, text=True)
    check(result.returncode == 0,
          f"mpuface gallery check failed ({result.returncode}):\n{result.stdout}{result.stderr}")


def run_main(main):
    """Runs a test's main(): prints the failure and exits 1 on TestFailure."""
    start = time.monotonic()
    try:
        main()
    except TestFailure as failure:
        print(f"FAIL: {failure}", file=sys.stderr)
        sys.exit(1)
    print(f"PASS in {time.monotonic() - start:.1f} s")
