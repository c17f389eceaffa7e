"""tools/earlier_export.py: a copy whose fused graph has the earlier interface, refused over a non-empty directory."""

from __future__ import annotations

import onnx

from nudge import manifest as mf
from tools import earlier_export


def test_the_copy_lists_and_holds_the_first_four_outputs(artifacts, tmp_path, capsys):
    out = tmp_path / "earlier"
    assert earlier_export.main([str(artifacts), str(out)]) == 0
    for d in ("reacher", "nav2d"):
        m = mf.load(out / d)  # the manifest's sha256 of the rewritten graph checks out
        assert set(m.optional_graphs) == {mf.ADJUST} and not (out / d / "adjust_v2.onnx").exists()
        spec = m.optional_graphs[mf.ADJUST]
        assert spec.file == "adjust.onnx"
        assert [t.name for t in spec.outputs] == ["point", "anchored", "decoded", "reconstruction_error"]
        assert [o.name for o in onnx.load(str(out / d / spec.file)).graph.output] == [t.name for t in spec.outputs]
        assert len(mf.load(artifacts / d).optional_graphs[mf.ADJUST_V2].outputs) == 6  # the source is untouched
    assert earlier_export.main([str(artifacts), str(out)]) == 2
    assert "exists and is not empty" in capsys.readouterr().err
    assert earlier_export.main([str(artifacts)]) == 2
