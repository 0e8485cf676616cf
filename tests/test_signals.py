"""Named signals over one flat vector, and the Log storing them as blocks."""

import numpy as np
import pytest

from interact import ConfigurationError, Log, SignalError
from interact.signals import SignalLayout, SignalRecord


def test_a_record_reads_scalars_as_floats_and_vectors_as_read_only_views():
    layout = SignalLayout([("q", 3), ("flag", ()), ("m", (2, 2))])
    record = layout.record([1.0, 2.0, 3.0, 1.0, 4.0, 5.0, 6.0, 7.0])
    assert record["flag"] == 1.0 and isinstance(record["flag"], float)
    assert record["q"].tolist() == [1.0, 2.0, 3.0]
    assert record["m"].tolist() == [[4.0, 5.0], [6.0, 7.0]]
    with pytest.raises(ValueError, match="read-only"):
        record["q"][0] = 9.0
    assert list(record) == ["q", "flag", "m"] and len(record) == 3 and "q" in record
    assert dict(record.items())["flag"] == 1.0


def test_layouts_refuse_repeated_names_bad_shapes_and_wrong_sizes():
    with pytest.raises(ConfigurationError, match="once"):
        SignalLayout([("q", 3), ("q", 1)])
    with pytest.raises(ConfigurationError, match="shape"):
        SignalLayout([("q", -1)])
    with pytest.raises(ConfigurationError, match=r"needs shape \(3,\)"):
        SignalLayout([("q", 3)]).record([1.0, 2.0])
    with pytest.raises(SignalError, match="available: q"):
        SignalLayout([("q", 3)]).entry("dq")


def test_the_log_stores_a_record_as_a_block_and_reads_it_like_loose_series():
    layout = SignalLayout([("q", 2), ("flag", ())])
    as_blocks, loose = Log(), Log()
    for k in range(3000):  # past the first chunk: the block grows
        values = [0.1 * k, -0.1 * k, float(k % 2)]
        as_blocks.append_groups(1e-3 * k, [("obs.", SignalRecord(layout, np.array(values)))])
        loose.append(1e-3 * k, {"obs.q": np.array(values[:2]), "obs.flag": values[2]})
    assert as_blocks.names == loose.names == ["obs.flag", "obs.q"]
    for name in loose.names:
        np.testing.assert_array_equal(as_blocks[name], loose[name])
    np.testing.assert_array_equal(as_blocks.time, loose.time)


def test_a_name_of_a_block_that_later_arrives_loose_keeps_its_history():
    layout = SignalLayout([("a", ()), ("b", 2)])
    log = Log()
    log.append_groups(0.0, [("", layout.record([1.0, 2.0, 3.0]))])
    log.append(0.1, {"a": 4.0})  # "b" missing from this row: NaN
    log.append_groups(0.2, [("", layout.record([5.0, 6.0, 7.0]))])
    assert log["a"].tolist() == [1.0, 4.0, 5.0]
    assert log["b"][0].tolist() == [2.0, 3.0] and np.all(np.isnan(log["b"][1]))
    assert log["b"][2].tolist() == [6.0, 7.0]


def test_a_series_that_changes_shape_is_refused_by_name():
    log = Log()
    log.append(0.0, {"x": np.zeros(2)})
    with pytest.raises(ConfigurationError, match="x"):
        log.append(0.1, {"x": np.zeros(3)})


def test_a_logged_run_saves_and_loads_its_blocks(tmp_path):
    layout = SignalLayout([("q", 2)])
    log = Log({"seed": 1})
    for k in range(5):
        log.append_groups(0.1 * k, [("obs.", layout.record([k, -k]))])
    again = Log.load(log.save(tmp_path / "run"))
    np.testing.assert_array_equal(again["obs.q"], log["obs.q"])
