"""The Python module against a small synthetic gallery: numpy scans, enroll / identify / verify /
remove, errors as mpuface.Error with their status code, and identifies from two threads at once.

Run by CTest: /usr/bin/python3 -m pytest tests/python (PYTHONPATH = build/python,
MPUFACE_CLI = the mpuface binary, MPUFACE_TEST_TMP = a scratch folder)."""
import os
import subprocess
import threading

import numpy as np
import pytest

import mpuface

TMP = os.environ.get("MPUFACE_TEST_TMP", "/tmp/mpuface_python_test")


@pytest.fixture(scope="module")
def dataset():
    out = os.path.join(TMP, "data")
    if not os.path.exists(os.path.join(out, "manifest.csv")):
        subprocess.run([os.environ["MPUFACE_CLI"], "synth", "--subjects", "3", "--seed", "5",
                        "--categories", "frontal1,frontal2", "--out", out], check=True,
                       capture_output=True)
    return out


@pytest.fixture(scope="module")
def engine(dataset):
    db = os.path.join(TMP, "g.db")
    if os.path.exists(db):
        os.remove(db)
    e = mpuface.Engine(db, matcher="adaptive-cpu")
    for s in ("cara1", "cara2", "cara3"):
        r = e.enroll(os.path.join(dataset, f"{s}_frontal1.ply"), s)
        assert r.template_id > 0 and r.landmarks in ("hk", "fallback", "reference")
    return e


def test_read_scan_gives_numpy_arrays(dataset):
    s = mpuface.read_scan(os.path.join(dataset, "cara1_frontal1.ply"))
    assert s["points"].dtype == np.float32 and s["points"].shape[1] == 3
    assert s["points"].shape[0] > 1000
    assert s["triangles"].shape[1] == 3 and s["triangles"].max() < s["points"].shape[0]


def test_identify_verify_and_remove(engine, dataset):
    probe = os.path.join(dataset, "cara2_frontal2.ply")
    r = engine.identify(probe, k=3)
    assert [c.rank for c in r.candidates] == [1, 2, 3]
    assert r.candidates[0].subject == "cara2"
    assert r.candidates[0].score > r.candidates[1].score
    # No cohort in this gallery: the normalised score is the raw one.
    assert all(c.normalised_score == c.score for c in r.candidates)
    v = engine.verify(probe, "cara2")
    assert v.accepted and v.score >= v.threshold
    assert v.normalised_score == v.score
    assert not engine.verify(probe, "cara1").accepted
    # The probe as an array of points gives the same ranking.
    points = mpuface.read_scan(probe)["points"]
    assert engine.identify(points, k=1).candidates[0].subject == "cara2"
    assert engine.stats().templates == 3
    assert engine.remove("cara3") == 1
    with pytest.raises(mpuface.Error) as e:
        engine.remove("cara3")
    assert e.value.code == "not_found"
    assert engine.stats().subjects == 2


def test_errors_carry_the_status_code(engine, tmp_path):
    bad = tmp_path / "bad.ply"
    bad.write_text("ply\nformat ascii 1.0\nelement vertex 5\nend_header\n1 2\n")
    with pytest.raises(mpuface.Error) as e:
        mpuface.read_scan(str(bad))
    assert e.value.code == "refused_input" and "bad.ply" in str(e.value)
    with pytest.raises(mpuface.Error) as e:
        mpuface.read_scan(str(tmp_path / "missing.ply"))
    assert e.value.code == "io_error"
    with pytest.raises(ValueError):
        engine.identify(np.zeros((4, 2), dtype=np.float32))


def test_identifies_from_two_threads(engine, dataset):
    # Both calls run with the GIL released; the barrier makes them overlap for certain.
    probe = os.path.join(dataset, "cara1_frontal2.ply")
    barrier = threading.Barrier(2)
    results = []

    def run():
        barrier.wait()
        results.append(engine.identify(probe, k=1).candidates[0].subject)

    threads = [threading.Thread(target=run) for _ in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert results == ["cara1", "cara1"]
