# SPDX-License-Identifier: Apache-2.0
# Copyright (c) 2026 the limo-calib authors
# The Python module limo_calib: the same answer as the CLI bit for bit, numpy input of every
# dtype and layout, errors as exceptions, rigs as paths or dicts, assemble, simulate, the
# progress callback and the GIL, the stub file, and docs/python.md's example on a simulated bag.
import ast
import os
import pathlib
import subprocess
import sys

import numpy as np
import pytest

import limo_calib
from conftest import ROOM_POINTS, SPEED_RPM, THREADS, cli, run_cli

SOURCE = pathlib.Path(os.environ.get("LIMO_SOURCE_DIR", pathlib.Path(__file__).parents[2]))
PYI = pathlib.Path(limo_calib.__file__).with_name("limo_calib.pyi")


# --- the same answer as the CLI ---------------------------------------------------------------


def test_same_result_as_the_cli_bit_for_bit(cli_files, tmp_path):
    d = cli_files
    cli_yaml = tmp_path / "cli.yaml"
    run_cli("--reproducible", "calibrate", "--quiet", "--threads", str(THREADS),
            "--points", str(d / "scan.pcd"), "--encoder", str(d / "encoder.csv"),
            "--rig", str(d / "initial.yaml"), "--output", str(cli_yaml))
    rec = limo_calib.read_files(d / "scan.pcd", d / "encoder.csv", rig=d / "initial.yaml")
    result = limo_calib.calibrate(rec, str(d / "initial.yaml"), threads=THREADS)
    py_yaml = tmp_path / "py.yaml"
    result.to_yaml(py_yaml, reproducible=True)
    assert py_yaml.read_text() == cli_yaml.read_text()
    assert result.to_yaml(reproducible=True) == cli_yaml.read_text()
    # The result file reads back as a rig with the very same numbers.
    assert limo_calib.read_rig(cli_yaml)["extrinsic"] == result.extrinsic

    # Recording(*read_points(p), *read_encoder(e)) and a dict rig: the same extrinsic.
    rec2 = limo_calib.Recording(*limo_calib.read_points(d / "scan.pcd"),
                                *limo_calib.read_encoder(d / "encoder.csv"))
    rig_dict = limo_calib.read_rig(d / "initial.yaml")
    assert isinstance(rig_dict, dict) and set(rig_dict) >= {"extrinsic", "motor"}
    result2 = limo_calib.calibrate(rec2, rig_dict, threads=THREADS)
    assert result2.extrinsic == result.extrinsic
    assert result2.time_offset_s == result.time_offset_s
    assert result2.stddev == result.stddev


def test_result_fields(room, room_run):
    r = room_run["result"]
    assert r.verdict == "ok" and r.converged
    assert set(r.extrinsic) == {"roll_deg", "pitch_deg", "yaw_deg", "x_m", "y_m", "z_m"}
    truth = room.truth["extrinsic"]
    assert abs(r.extrinsic["roll_deg"] - truth["roll_deg"]) < 0.05
    assert abs(r.extrinsic["pitch_deg"] - truth["pitch_deg"]) < 0.05
    assert abs(r.extrinsic["x_m"] - truth["x_m"]) < 0.005
    assert abs(r.extrinsic["y_m"] - truth["y_m"]) < 0.005
    assert set(r.stddev) >= {"roll_deg", "pitch_deg", "x_m", "y_m"}
    assert all(v > 0 for v in r.stddev.values())
    assert set(r.parameter_verdicts) == set(r.stddev)
    assert isinstance(r.hints, list) and isinstance(r.warnings, list)
    m = r.matrix
    assert m.shape == (4, 4) and m.dtype == np.float64
    np.testing.assert_allclose(m[:3, :3] @ m[:3, :3].T, np.eye(3), atol=1e-12)
    np.testing.assert_array_equal(m[3], [0, 0, 0, 1])
    assert m[0, 3] == r.extrinsic["x_m"] and m[1, 3] == r.extrinsic["y_m"]
    # One entry per recording.
    assert len(r.recordings) == 1
    assert r.recordings[0]["weight"] == 1.0
    assert r.recordings[0]["information_share"]["x_m"] == pytest.approx(1.0)
    for rr in r.recordings:
        assert rr["input_points"] == len(room.recording) and rr["used_points"] > 0
        assert set(rr["information_share"]) == set(r.stddev)
    assert r.rig["extrinsic"] == r.extrinsic
    assert r.rig["motor"]["time_offset_s"] == r.time_offset_s
    assert r.initial["extrinsic"] == room.initial["extrinsic"]
    assert r.to_dict()["calibration"]["verdict"] == "ok"
    assert "Result(verdict='ok'" in repr(r)
    # A result is a rig: calibrating again from it starts at the answer.
    assert limo_calib.read_rig(r)["extrinsic"] == r.extrinsic


def test_rig_as_path_and_as_dict_give_the_same_result(room, room_run, tmp_path):
    # room_run calibrated from the dict room.initial; here from a YAML file of it.
    first = room_run["result"]
    path = tmp_path / "initial.yaml"
    rig_text = "".join(
        f"{section}:\n" + "".join(f"  {k}: '{v}'\n" if isinstance(v, str) else f"  {k}: {v!r}\n"
                                  for k, v in keys.items())
        for section, keys in room.initial.items())
    path.write_text(rig_text)
    assert limo_calib.read_rig(path) == room.initial
    again = limo_calib.calibrate(room.recording, path, threads=THREADS)
    assert again.to_yaml(reproducible=True) == first.to_yaml(reproducible=True)


def test_joint_calibration_of_two_recordings(room):
    # Two recordings of one rig: the two halves of the room's turn.
    r = room.recording
    half = len(r) // 2
    first = limo_calib.Recording(r.points[:half], r.times[:half], r.encoder_times,
                                 r.encoder_angles, name="first half")
    second = limo_calib.Recording(r.points[half:], r.times[half:], r.encoder_times,
                                  r.encoder_angles, name="second half")
    result = limo_calib.calibrate([first, second], room.initial, threads=THREADS)
    assert [rr["name"] for rr in result.recordings] == ["first half", "second half"]
    assert result.verdict in ("ok", "weak")
    for p in result.stddev:
        shares = [r["information_share"][p] for r in result.recordings]
        assert abs(sum(shares) - 1.0) < 1e-9


# --- numpy input ------------------------------------------------------------------------------


def test_float32_and_float64_points(small_arrays):
    points, times, enc_t, enc_a = small_arrays
    p32 = points.astype(np.float32)
    a = limo_calib.Recording(p32, times, enc_t, enc_a)
    b = limo_calib.Recording(p32.astype(np.float64), times, enc_t, enc_a)
    np.testing.assert_array_equal(a.points, b.points)
    assert a.points.dtype == np.float64 and a.points.shape == (50, 3)
    c = limo_calib.Recording(points.tolist(), list(times), enc_t, enc_a)  # plain lists work
    np.testing.assert_array_equal(c.points, points)
    d = limo_calib.Recording(points.astype(np.int64), times, enc_t, enc_a)
    np.testing.assert_array_equal(d.points, points.astype(np.int64))


def test_non_contiguous_points(small_arrays):
    points, times, enc_t, enc_a = small_arrays
    fortran = np.asfortranarray(points)
    wide = np.zeros((50, 6))
    wide[:, ::2] = points
    strided = wide[:, ::2]
    reversed_rows = points[::-1][::-1]
    assert not strided.flags.c_contiguous and not fortran.flags.c_contiguous
    for p in (fortran, strided, reversed_rows, np.asfortranarray(points.astype(np.float32))):
        r = limo_calib.Recording(p, times[::1], enc_t, enc_a)
        np.testing.assert_array_equal(r.points, p.astype(np.float64))
    r = limo_calib.Recording(points, np.repeat(times, 2)[::2], enc_t, enc_a)
    np.testing.assert_array_equal(r.times, times)


def test_views_share_the_cpp_storage(small_arrays):
    points, times, enc_t, enc_a = small_arrays
    r = limo_calib.Recording(points, times, enc_t, enc_a, intensity=np.ones(50), name="tiny")
    a, b = r.points, r.points
    assert a.__array_interface__["data"][0] == b.__array_interface__["data"][0]
    assert not a.flags.writeable
    with pytest.raises(ValueError):
        a[0, 0] = 1.0
    assert a.base is not None
    del r  # the view keeps the recording alive
    np.testing.assert_array_equal(a, points)
    r = limo_calib.Recording(points, times, enc_t, enc_a, intensity=np.ones(50), name="tiny")
    assert len(r) == 50 and r.name == "tiny" and r.intensity.dtype == np.float32
    np.testing.assert_array_equal(r.encoder_times, enc_t)
    np.testing.assert_array_equal(r.encoder_angles, enc_a)
    assert "tiny" in repr(r) and "50 points" in repr(r)


@pytest.mark.parametrize("change, message", [
    (lambda p, t, et, ea: (p[:, :2], t, et, ea), "N x 3"),
    (lambda p, t, et, ea: (p.ravel(), t, et, ea), "N x 3"),
    (lambda p, t, et, ea: (p[:, :, None], t, et, ea), "N x 3"),
    (lambda p, t, et, ea: (p, t[:-1], et, ea), "times: 49 values for 50 points"),
    (lambda p, t, et, ea: (p, t[:, None], et, ea), "1-D"),
    (lambda p, t, et, ea: (p, t, et, ea[:-1]), "encoder_angles"),
    (lambda p, t, et, ea: (p, t, et[::-1].copy(), ea), "strictly increasing"),
    (lambda p, t, et, ea: (p, t, et[:1], ea[:1]), "fewer than 2"),
    (lambda p, t, et, ea: (np.where(np.arange(150).reshape(50, 3) == 7, np.nan, p), t, et, ea),
     "row 2 is not finite"),
    (lambda p, t, et, ea: (p, np.where(np.arange(50) == 3, np.inf, t), et, ea), "not finite"),
    (lambda p, t, et, ea: (p, t, np.where(np.arange(13) == 3, np.nan, et), ea), "not finite"),
    (lambda p, t, et, ea: ("points", t, et, ea), "N x 3"),
])
def test_bad_arrays_raise_input_error(small_arrays, change, message):
    args = change(*small_arrays)
    with pytest.raises(limo_calib.InputError, match=message) as info:
        limo_calib.Recording(*args)
    assert isinstance(info.value, limo_calib.Error) and isinstance(info.value, RuntimeError)
    assert info.value.code == "invalid input data"


def test_intensity_length_mismatch(small_arrays):
    with pytest.raises(limo_calib.InputError, match="intensity"):
        limo_calib.Recording(*small_arrays, intensity=np.ones(3))


# --- errors -----------------------------------------------------------------------------------


def test_missing_files_raise_io_error(tmp_path, room):
    missing = tmp_path / "missing"
    for call in (lambda: limo_calib.read_points(missing / "scan.pcd"),
                 lambda: limo_calib.read_encoder(missing / "encoder.csv"),
                 lambda: limo_calib.read_files(missing / "scan.pcd", missing / "e.csv"),
                 lambda: limo_calib.read_bag(missing / "scan.bag"),
                 lambda: limo_calib.read_rig(missing / "rig.yaml"),
                 lambda: limo_calib.calibrate(room.recording, str(missing / "rig.yaml"))):
        with pytest.raises(limo_calib.IoError) as info:
            call()
        assert str(missing) in str(info.value)
        assert info.value.code == "i/o error"


def test_bad_config_raises_config_error(room):
    rec = room.recording
    with pytest.raises(limo_calib.ConfigError, match="thredas"):
        limo_calib.calibrate(rec, room.initial, config={"solver": {"thredas": 2}})
    with pytest.raises(limo_calib.ConfigError, match="method"):
        limo_calib.calibrate(rec, room.initial, method="fancy")
    with pytest.raises(limo_calib.ConfigError, match="time_offset"):
        limo_calib.calibrate(rec, room.initial, time_offset="maybe")
    with pytest.raises(limo_calib.ConfigError):
        limo_calib.calibrate(rec, room.initial, config={"solver": {"threads": object()}})
    with pytest.raises(limo_calib.ConfigError):
        limo_calib.calibrate(rec, room.initial, config=42)


def test_bad_rig_keys_raise(room):
    rig = {k: dict(v) for k, v in room.initial.items()}
    rig["extrinsic"]["rol_deg"] = rig["extrinsic"].pop("roll_deg")
    with pytest.raises(limo_calib.Error, match="roll_deg"):
        limo_calib.calibrate(room.recording, rig)
    with pytest.raises(limo_calib.Error, match="rig"):
        limo_calib.calibrate(room.recording, 3.5)


def test_bad_recordings_argument(room):
    with pytest.raises(limo_calib.InputError, match="empty"):
        limo_calib.calibrate([], room.initial)
    with pytest.raises(limo_calib.InputError, match="Recording"):
        limo_calib.calibrate([room.recording, "x"], room.initial)


def test_an_exception_in_progress_stops_the_run(room):
    def progress(line):
        raise ValueError("stop: " + line)

    with pytest.raises(ValueError, match="stop: "):
        limo_calib.calibrate(room.recording, room.initial, threads=THREADS, progress=progress)


def test_uncovered_points_are_an_input_error(small_arrays, room):
    points, times, enc_t, enc_a = small_arrays
    rec = limo_calib.Recording(points, times + 100.0, enc_t, enc_a)
    with pytest.raises(limo_calib.InputError):
        limo_calib.calibrate(rec, room.initial)


# --- assemble, simulate, progress, GIL --------------------------------------------------------


def test_assemble(room, room_run):
    rec = room.recording
    before = limo_calib.assemble(rec, room.initial)
    after = limo_calib.assemble(rec, room_run["result"])
    for cloud in (before, after):
        assert cloud.ndim == 2 and cloud.shape[1] == 3 and cloud.dtype == np.float64
        assert 0.9 * len(rec) <= cloud.shape[0] <= len(rec)
    assert not np.array_equal(before, after)
    # The truth assembles the points closest to the calibrated ones.
    truth = limo_calib.assemble(rec, room.truth)
    assert np.abs(after - truth).max() < np.abs(before - truth).max()


def test_simulate_is_deterministic_by_seed():
    a = limo_calib.simulate("room", points=20000, seed=7)
    b = limo_calib.simulate("room", points=20000, seed=7)
    c = limo_calib.simulate("room", points=20000, seed=8)
    np.testing.assert_array_equal(a.recording.points, b.recording.points)
    np.testing.assert_array_equal(a.recording.times, b.recording.times)
    np.testing.assert_array_equal(a.recording.encoder_angles, b.recording.encoder_angles)
    assert a.truth == b.truth
    assert not np.array_equal(a.recording.points, c.recording.points)
    assert a.truth != c.truth
    rec, truth = a  # unpacks as (recording, truth)
    assert len(rec) == 20000 and truth == a.truth
    assert a.initial["motor"] == a.truth["motor"]
    with pytest.raises(limo_calib.ConfigError):
        limo_calib.simulate("room", points=1000, units="gradians")


def test_simulate_finds_its_data_without_LIMO_DATA_DIR():
    env = {k: v for k, v in os.environ.items() if k != "LIMO_DATA_DIR"}
    env["PYTHONPATH"] = str(pathlib.Path(limo_calib.__file__).resolve().parent)
    code = "import limo_calib; print(len(limo_calib.simulate(points=1000).recording))"
    done = subprocess.run([sys.executable, "-c", code], env=env, cwd="/", capture_output=True,
                          text=True)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "1000"


def test_progress_callback_gets_the_log_lines(room_run):
    lines = room_run["lines"]
    assert lines and all(isinstance(line, str) for line in lines)
    assert any(line.startswith("level") for line in lines)


def test_the_gil_is_released_while_calibrating(room_run):
    # A pure-Python counting thread kept a good part of its idle pace during the calibration
    # (measured on 2 cores, the calibration on 2 threads: about 35 % of it; with the GIL held
    # through Calibrate, about 1 %).
    assert room_run["seconds"] > 0.1
    rate = room_run["ticks"] / room_run["seconds"]
    print(f"counter thread: {rate:.0f} ticks/s calibrating, {room_run['idle_rate']:.0f} idle")
    assert rate > 0.1 * room_run["idle_rate"], room_run


# --- stubs and docs ---------------------------------------------------------------------------


def stub_names(tree):
    names = {}
    for node in tree.body:
        if isinstance(node, ast.ClassDef):
            members = set()
            for item in node.body:
                if isinstance(item, (ast.FunctionDef, ast.AsyncFunctionDef)):
                    members.add(item.name)
                elif isinstance(item, ast.AnnAssign) and isinstance(item.target, ast.Name):
                    members.add(item.target.id)
            names[node.name] = members
        elif isinstance(node, ast.FunctionDef):
            names[node.name] = set()
        elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
            names[node.target.id] = set()
        elif isinstance(node, ast.Assign):
            for t in node.targets:
                if isinstance(t, ast.Name):
                    names[t.id] = set()
    return names


def test_the_stub_file_covers_the_module():
    assert PYI.is_file(), f"{PYI} is not next to the module"
    assert PYI.read_text() == (SOURCE / "python" / "limo_calib.pyi").read_text()
    stubs = stub_names(ast.parse(PYI.read_text()))
    public = [n for n in dir(limo_calib) if not n.startswith("_")] + ["__version__"]
    missing = [n for n in public if n not in stubs]
    assert not missing, f"not in limo_calib.pyi: {missing}"
    for name in public:
        obj = getattr(limo_calib, name)
        if isinstance(obj, type) and not issubclass(obj, BaseException):
            members = [m for m in vars(obj) if not m.startswith("_") or m in
                       ("__init__", "__len__", "__iter__")]
            members = [m for m in members if m != "__init__" or name == "Recording"]
            gaps = [m for m in members if m not in stubs[name]]
            assert not gaps, f"limo_calib.pyi: {name} lacks {gaps}"
        if callable(obj):
            assert obj.__doc__ and len(obj.__doc__) > 20, f"{name} has no docstring"


def test_docs_include_the_example_verbatim():
    docs = (SOURCE / "docs" / "python.md").read_text()
    example = (SOURCE / "examples" / "python" / "calibrate_bag.py").read_text()
    assert example.strip() in docs


def test_docs_example_on_a_simulated_bag(tmp_path):
    if cli() is None:
        pytest.skip("LIMO_CLI is not set (the bag is written by `limo simulate --bag`)")
    run_cli("simulate", "--out", str(tmp_path), "--bag", str(tmp_path / "scan"), "--points",
            str(ROOM_POINTS), "--seed", "4", "--speed-rpm", str(SPEED_RPM), "--quiet")
    env = dict(os.environ, MPLBACKEND="Agg")
    example = SOURCE / "examples" / "python" / "calibrate_bag.py"
    done = subprocess.run([sys.executable, str(example), str(tmp_path / "scan"),
                           str(tmp_path / "initial.yaml"), str(tmp_path)],
                          env=env, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stdout + done.stderr
    assert "verdict: ok" in done.stdout
    assert (tmp_path / "result.yaml").is_file()
    try:
        import matplotlib  # noqa: F401
        assert (tmp_path / "clouds.png").stat().st_size > 10000
    except ImportError:
        assert "no plot" in done.stdout
    # read_bag + calibrate = `limo calibrate --bag`, bit for bit.
    cli_yaml = tmp_path / "cli_bag.yaml"
    run_cli("--reproducible", "calibrate", "--quiet", "--threads", str(THREADS), "--bag",
            str(tmp_path / "scan"), "--rig", str(tmp_path / "initial.yaml"), "-o", str(cli_yaml))
    rec = limo_calib.read_bag(tmp_path / "scan", rig=tmp_path / "initial.yaml")
    assert rec.windowed and len(rec) == ROOM_POINTS
    result = limo_calib.calibrate(rec, tmp_path / "initial.yaml", threads=THREADS)
    assert result.to_yaml(reproducible=True) == cli_yaml.read_text()
    # The bag and the simulator's plain files (exact point times; the bag's are whole
    # nanoseconds) give the same calibration up to that rounding.
    from_bag = limo_calib.read_rig(tmp_path / "result.yaml")["extrinsic"]
    rec = limo_calib.read_files(tmp_path / "scan.pcd", tmp_path / "encoder.csv",
                                rig=tmp_path / "initial.yaml")
    from_files = limo_calib.calibrate(rec, tmp_path / "initial.yaml").extrinsic
    for key, value in from_files.items():
        assert from_bag[key] == pytest.approx(value, abs=1e-8), key
