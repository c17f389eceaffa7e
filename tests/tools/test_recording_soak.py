"""tools/recording_soak.py writes its files through the Recorder on a tiny budget and reports the growth."""

import pytest

from tools import recording_soak


def test_recording_soak_smoke(tmp_path, capsys):
    recording_soak.main(["-n", "6", "--embedding-dim", "8", "--directory", str(tmp_path)])
    from service.recording.blueprint import KINDS

    # one warm-up file per (domain, kind), then 6 more
    assert len(list(tmp_path.glob("*.rrd"))) == 2 * len(KINDS) + 6
    out = capsys.readouterr().out
    assert "growth over 6 files" in out
    assert all(f"median {kind}" in out for kind in ("adjust", "describe", "extrapolate"))


def test_recording_soak_refuses_no_recordings():
    with pytest.raises(ValueError, match="recordings is 0; expected >= 1"):
        recording_soak.SoakConfig(recordings=0)
