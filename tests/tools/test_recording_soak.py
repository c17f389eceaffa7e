"""tools/recording_soak.py writes its files through the Recorder on a tiny budget and reports the growth."""

import pytest

from tools import recording_soak


def test_recording_soak_smoke(tmp_path, capsys):
    out = recording_soak.run(recording_soak.SoakConfig(recordings=6, embedding_dim=8, directory=str(tmp_path)))
    assert len(list(tmp_path.glob("*.rrd"))) == 6 + 6  # one warm-up file per (domain, kind), then 6 more
    assert set(out["times"]) == {"adjust", "describe", "extrapolate"}
    assert "growth over 6 files" in capsys.readouterr().out


def test_recording_soak_refuses_no_recordings():
    with pytest.raises(ValueError, match="recordings is 0; expected >= 1"):
        recording_soak.SoakConfig(recordings=0)
