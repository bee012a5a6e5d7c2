"""The streaming evaluator against `generator device replay`: the same counts give the same frame
bytes, and the same decoded messages as `generator device decode`."""

import json
import subprocess

import numpy as np
import pytest

import derailment as d
from conftest import FEMA, TABLE, in_ci


def records():
    """The built-in synthetic motion always; Kobe NIS000 when the real records are there."""
    out = ["suite:5"]
    kobe = FEMA / "RSN1111_KOBE_NIS000.AT2"
    if kobe.is_file():
        out.append(str(kobe))
    elif in_ci():
        pytest.fail(f"CI=true but {kobe} is missing")
    else:
        print(f"notice: {kobe} not found; replaying the synthetic motion only")
    return out


def cli_replay(exe, record, mode, tmp_path):
    frames, counts = tmp_path / f"{mode}.bin", tmp_path / f"{mode}.txt"
    subprocess.run(
        [exe, "device", "replay", record, "--pga", "4", "--bridge-freq", "2.9", "--mode", mode,
         "--table", TABLE, "--frames", frames, "--counts", counts],
        check=True, capture_output=True,
    )
    return frames.read_bytes(), np.loadtxt(counts, dtype=np.int32)


@pytest.mark.parametrize("mode", ["deck", "ground"])
def test_frames_are_byte_identical_to_generator_replay(generator_bin, tmp_path, mode):
    table = d.FragilityTable.load(TABLE)
    for record in records():
        want, counts = cli_replay(generator_bin, record, mode, tmp_path)
        assert len(want) > 0 and counts.size > 1000
        ev = d.Evaluator(table, d.Config(2.9, mode=mode))
        # pushed in uneven pieces: the evaluator's state carries over between calls
        msgs = []
        for piece in np.array_split(counts, [1, 777, 5000]):
            msgs += ev.push(piece)
        got = ev.take_frames()
        assert got == want, f"{record} {mode}: {len(got)} vs {len(want)} frame bytes"
        assert ev.take_frames() == b""
        assert ev.sample_index == counts.size and ev.dropped_messages == 0
        # the messages are the stream decoded, as the CLI decodes it
        assert msgs == d.decode(want, 100.0)
        out = subprocess.run(
            [generator_bin, "device", "decode", tmp_path / f"{mode}.bin", "--rate", "100"],
            check=True, capture_output=True, text=True,
        ).stdout
        assert msgs == [json.loads(line) for line in out.splitlines()]
        kinds = [m["type"] for m in msgs]
        assert kinds[0] == "event_start" and "event_end" in kinds


def test_config_as_dict_and_refusals():
    table = d.FragilityTable.load(TABLE)
    ev = d.Evaluator(table, {"bridge_freq": 2.9, "rate_hz": 200.0})
    assert ev.state is None
    assert ev.push(np.zeros(10, dtype=np.int32)) == []
    assert ev.state == {"level": "normal", "faults": [], "in_event": False, "safe": True}
    a, b = ev.alpha_beta
    assert (a, b) == pytest.approx(table.alpha_beta(2.9), rel=1e-12)
    caution, stop = ev.thresholds_m
    assert table.pf(caution, 2.9) == pytest.approx(0.1, abs=1e-3)
    assert table.pf(stop, 2.9) == pytest.approx(0.5, abs=1e-3)
    with pytest.raises(ValueError, match="refused by firmware_core: bridge frequency outside"):
        d.Evaluator(table, d.Config(9.0))
    with pytest.raises(ValueError, match="sample rate outside 50..=1000 Hz"):
        d.Evaluator(table, d.Config(2.9, rate_hz=10.0))
    with pytest.raises(ValueError, match='must be "deck" or "ground"'):
        d.Config(2.9, mode="pier")
    with pytest.raises(TypeError, match="int32"):
        ev.push(np.zeros(10, dtype=np.int64))
    with pytest.raises(TypeError, match="Config or a dict"):
        d.Evaluator(table, 2.9)


def test_decode_reports_a_corrupt_frame_and_goes_on():
    table = d.FragilityTable.load(TABLE)
    ev = d.Evaluator(table, d.Config(2.9))
    t = np.arange(3000) / 100.0
    counts = (30000 * np.sin(2 * np.pi * 1.5 * t)).astype(np.int32)
    ev.push(counts)
    frames = ev.take_frames()
    good = d.decode(bytes(frames))
    assert good and all(m["type"] != "error" for m in good)
    end = frames.index(0)
    # the first frame replaced by COBS [0x02, 0x09]: the raw byte 9, no message variant
    bad = b"\x02\x09\x00" + bytes(frames[end + 1:])
    items = d.decode(bad)
    assert items[0] == {"type": "error", "offset": 2, "reason": "message frame does not decode"}
    assert items[1:] == good[1:]
    # an unfinished frame at the end is ignored
    assert d.decode(bytes(frames) + b"\x05\x01") == good
