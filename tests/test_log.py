"""The log: series, metrics, save/load without pickle, CSV; the run loop."""

import io
import json
import zipfile

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from interact import Command, ControllerError, Log, LogFormatError, SignalError, run
from interact.log import peak, rms, settling_time
from interact.sim.arm import Simulator


def test_series_stack_by_name_and_pad_late_arrivals():
    log = Log({"seed": 1})
    log.append(0.0, {"a": np.array([1.0, 2.0])})
    log.append(0.1, {"a": np.array([3.0, 4.0]), "b": 5.0})
    assert log["a"].shape == (2, 2)
    assert np.isnan(log["b"][0]) and log["b"][1] == 5.0
    with pytest.raises(SignalError, match="available: a, b"):
        log["c"]


def test_save_and_load_round_trip_without_pickle(tmp_path):
    log = Log({"seed": 7, "gains": np.array([1.0, 2.0])})
    for k in range(5):
        log.append(0.001 * k, {"x": np.array([k, -k], dtype=float), "flag": float(k % 2)})
    path = log.save(tmp_path / "run")
    assert path.suffix == ".npz"
    with np.load(path, allow_pickle=False) as archive:
        assert all(archive[name].dtype != object for name in archive.files)
    again = Log.load(path)
    assert again.metadata == {"seed": 7, "gains": [1.0, 2.0]}
    assert np.array_equal(again.time, log.time)
    assert np.array_equal(again["x"], log["x"])
    assert zipfile.is_zipfile(path)
    assert not list(tmp_path.glob("*.tmp"))


def test_csv_flattens_vectors_into_columns(tmp_path):
    log = Log()
    log.append(0.0, {"x": np.array([1.0, 2.0]), "y": 3.0})
    path = log.to_csv(tmp_path / "run.csv")
    header, row = path.read_text().splitlines()
    assert header == "time,x[0],x[1],y"
    assert [float(v) for v in row.split(",")] == [0.0, 1.0, 2.0, 3.0]


def test_metrics_against_closed_forms():
    t = np.linspace(0.0, 1.0, 100001)
    assert rms(np.sin(2 * np.pi * 5 * t), None) == pytest.approx(1 / np.sqrt(2), rel=1e-4)
    assert peak(np.array([1.0, -3.0, np.nan])) == 3.0
    response = 1.0 - np.exp(-t / 0.1)
    assert settling_time(t, response, 1.0, 0.02) == pytest.approx(-0.1 * np.log(0.02), abs=1e-4)
    assert settling_time(t, np.sin(20 * t), 0.0, 0.1) == float("inf")


class Hold:
    def __init__(self, robot):
        self.robot = robot
        self.resets = 0

    def reset(self, observation):
        self.resets += 1

    def step(self, t, observation):
        return Command(self.robot.gravity(observation["q"]), {"t_seen": t})


def test_run_logs_one_row_per_control_period(smart):
    sim = Simulator(smart, q0=np.radians([120.0, -60.0, 120.0]))
    controller = Hold(smart)
    log = run(sim, controller, 0.05)
    assert controller.resets == 1
    assert len(log) == 50
    assert np.allclose(log.time, 1e-3 * np.arange(50))
    assert np.allclose(log["ctrl.t_seen"], log.time)
    for name in (
        "obs.q",
        "obs.dq",
        "obs.wrench",
        "cmd.effort",
        "true.tip_pose",
        "true.contact_force",
    ):
        assert name in log
    assert sim.time == pytest.approx(0.05)
    json.dumps(log.metadata)


def test_run_rejects_a_controller_that_returns_no_command(smart):
    class Broken(Hold):
        def step(self, t, observation):
            return np.zeros(3)

    with pytest.raises(ControllerError, match="not a Command"):
        run(Simulator(smart, q0=np.radians([120.0, -60.0, 120.0])), Broken(smart), 0.01)


# ------------------------------------------------------------------ hostile files


def _archive(path, entries):
    """Write an npz by hand: name -> array, or name -> raw bytes of the member."""
    with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED) as archive:
        for name, value in entries.items():
            if isinstance(value, bytes):
                archive.writestr(name, value)
            else:
                buffer = io.BytesIO()
                np.lib.format.write_array(buffer, np.asarray(value), allow_pickle=False)
                archive.writestr(name, buffer.getvalue())
    return path


def _npy_header(shape, dtype="<f8"):
    buffer = io.BytesIO()
    header = {"descr": dtype, "fortran_order": False, "shape": shape}
    np.lib.format.write_array_header_1_0(buffer, header)  # magic string included
    return buffer.getvalue()


TIME = np.arange(3.0)
META = np.array(json.dumps({"seed": 1}))


@pytest.mark.parametrize(
    "entries, words",
    [
        ({"time.npy": TIME, "x.npy": np.ones(3)}, "no '__meta__'"),
        ({"time.npy": TIME, "__meta__.npy": np.array("{not json")}, "is not JSON"),
        ({"time.npy": TIME, "__meta__.npy": np.array("[1, 2]")}, "not a JSON object"),
        ({"__meta__.npy": META, "x.npy": np.ones(3)}, "no numeric 1-D 'time'"),
        ({"time.npy": TIME, "__meta__.npy": META, "x.npy": np.ones(5)}, "5 rows for 3"),
        ({"time.npy": TIME, "__meta__.npy": META, "x.npy": np.array(["a", "b", "c"])}, "numeric"),
        ({"time.npy": TIME, "__meta__.npy": META, "x.npy": _npy_header((10**11,))}, "declares"),
        ({"time.npy": TIME, "__meta__.npy": META, "notes.txt": b"hello"}, "not an .npy"),
        ({"time.npy": TIME, "__meta__.npy": META, "x.npy": b"\x93NUMPY garbage"}, "damaged"),
    ],
)
def test_load_refuses_a_malformed_archive_with_a_named_error(entries, words, tmp_path):
    path = _archive(tmp_path / "bad.npz", entries)
    with pytest.raises(LogFormatError, match=words) as caught:
        Log.load(path)
    assert str(path) in str(caught.value)


def test_load_refuses_files_that_are_not_archives(tmp_path):
    np.save(tmp_path / "plain.npy", np.ones(3))
    (tmp_path / "noise.npz").write_bytes(np.random.default_rng(0).bytes(4096))
    for name in ("plain.npy", "noise.npz"):
        with pytest.raises(LogFormatError, match="not an .npz archive"):
            Log.load(tmp_path / name)
    with pytest.raises(FileNotFoundError, match="no log file"):
        Log.load(tmp_path / "absent.npz")


def test_load_refuses_pickled_objects(tmp_path):
    path = tmp_path / "pickled.npz"
    np.savez(path, time=TIME, __meta__=META, x=np.array([{"a": 1}] * 3, dtype=object))
    with pytest.raises(LogFormatError, match="Python objects"):
        Log.load(path)


@settings(max_examples=150, deadline=2000)
@given(data=st.binary(max_size=600), cut=st.integers(min_value=0, max_value=2000))
def test_any_bytes_load_as_a_log_or_raise_the_named_error(data, cut, tmp_path_factory):
    """Random bytes, and a real log cut short or with random bytes spliced in."""
    folder = tmp_path_factory.mktemp("fuzz")
    log = Log({"seed": 3})
    for k in range(4):
        log.append(0.1 * k, {"x": np.array([k, 2.0 * k])})
    genuine = log.save(folder / "real").read_bytes()
    for blob in (data, genuine[:cut], genuine[:cut] + data + genuine[cut + len(data) :]):
        path = folder / "candidate.npz"
        path.write_bytes(blob)
        try:
            loaded = Log.load(path)
        except LogFormatError:
            continue
        # A splice may rename an entry (names carry no checksum): whatever loads is whole.
        assert all(len(loaded[name]) == len(loaded.time) for name in loaded.names)
