# SPDX-License-Identifier: Apache-2.0
# Copyright (c) 2026 the limo-calib authors
# Shared fixtures of the limo_calib pytest suite (run by ctest as python_limo_calib with
# PYTHONPATH=<build>/python and LIMO_CLI=<build>/bin/limo): one small simulated room, calibrated
# once per session, and the CLI's files of another.
import os
import subprocess
import threading
import time

import numpy as np
import pytest

import limo_calib

# 100k points over a full motor turn (0.5 s at 120 rpm): about 0.5 s per calibration on 2
# threads, verdict ok.
ROOM_POINTS = 100000
SPEED_RPM = 120
THREADS = 2


def cli():
    """The built `limo`, or None (the CLI tests are skipped without it)."""
    path = os.environ.get("LIMO_CLI")
    return path if path and os.access(path, os.X_OK) else None


def run_cli(*args, cwd=None):
    path = cli()
    if path is None:
        pytest.skip("LIMO_CLI is not set (the limo CLI is not built)")
    done = subprocess.run([path, *args], cwd=cwd, capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    return done


@pytest.fixture(scope="session")
def room():
    """A simulated room: limo_calib.Simulation (recording, truth, initial)."""
    return limo_calib.simulate("room", points=ROOM_POINTS, seed=5, speed_rpm=SPEED_RPM)


@pytest.fixture(scope="session")
def room_run(room):
    """The room calibrated once, with a progress callback and a Python thread counting while it
    runs (to see that the GIL is released)."""
    lines = []
    count = [0]
    stop = threading.Event()

    def counter():
        while not stop.is_set():
            count[0] += 1

    thread = threading.Thread(target=counter)
    thread.start()
    try:
        time.sleep(0.05)
        idle_start, t_idle = count[0], time.perf_counter()
        time.sleep(0.2)  # the counter's pace while this thread waits without the GIL
        idle_rate = (count[0] - idle_start) / (time.perf_counter() - t_idle)
        before = count[0]
        t0 = time.perf_counter()
        result = limo_calib.calibrate(
            room.recording, room.initial, threads=THREADS, progress=lines.append
        )
        seconds = time.perf_counter() - t0
        during = count[0] - before
    finally:
        stop.set()
        thread.join()
    return {"result": result, "lines": lines, "ticks": during, "seconds": seconds,
            "idle_rate": idle_rate}


@pytest.fixture(scope="session")
def cli_files(tmp_path_factory):
    """`limo simulate` files (scan.pcd, encoder.csv, initial.yaml, truth.yaml) of another room."""
    d = tmp_path_factory.mktemp("cli_sim")
    run_cli("simulate", "--scene", "room", "--points", str(ROOM_POINTS), "--seed", "4",
            "--speed-rpm", str(SPEED_RPM), "--quiet", "--out", str(d))
    return d


@pytest.fixture
def small_arrays():
    """Points, times and a covering encoder stream of a tiny synthetic recording."""
    rng = np.random.default_rng(1)
    n = 50
    points = rng.uniform(-5, 5, size=(n, 3))
    times = np.linspace(0.0, 1.0, n)
    enc_t = np.linspace(-0.1, 1.1, 13)
    enc_a = enc_t * 2.5
    return points, times, enc_t, enc_a
