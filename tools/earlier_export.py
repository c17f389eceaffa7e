"""A copy of an export as an earlier build wrote it: its fused Adjust graph as ``adjust`` without the outputs added
since (E_tau of the answers; ``adjust_v2`` now), so that a checkout from before serves it with its fused graph
beside this one (``tools/bench_scale.py --baseline-artifacts``) and this build's compatibility with it can be
checked.

    python tools/earlier_export.py artifacts /tmp/earlier      # then --baseline-artifacts /tmp/earlier

Every domain directory is copied (recordings left out); the fused graph keeps its first four outputs (the
nodes behind the others stay, unused) under the earlier name and file, and the manifest lists that interface
and the file's sha256. The
free-text encoder's directory, when there is one, is linked, not copied.
"""

from __future__ import annotations

import sys
from pathlib import Path

if __package__ in (None, ""):
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import shutil

import onnx

from nudge import manifest as mf

def write(source: Path, out: Path) -> Path:
    """``source`` (an artifacts directory) copied to ``out`` with every fused graph as exported before."""
    source, out = Path(source), Path(out)
    out.mkdir(parents=True, exist_ok=True)
    for d in sorted(source.iterdir()):
        if not (d / mf.MANIFEST).is_file():
            if d.is_dir() and d.name == "text":
                (out / d.name).symlink_to(d.resolve())
            continue
        shutil.copytree(d, out / d.name, ignore=shutil.ignore_patterns("*.rrd"))
        m = mf.load(out / d.name)
        spec = m.optional_graphs.pop(mf.ADJUST_V2, None)
        if spec is None:
            continue
        earlier = mf.optional_graphs(m.layout, m.embedding_dim)[mf.ADJUST]
        graph = onnx.load(str(out / d.name / spec.file))
        del graph.graph.output[len(earlier.outputs):]
        graph.graph.name = mf.ADJUST
        onnx.save(graph, str(out / d.name / earlier.file))
        (out / d.name / spec.file).unlink()
        m.files.pop(spec.file)
        m.optional_graphs[mf.ADJUST] = earlier
        m.write(out / d.name)
    return out


def main(argv: list[str] | None = None) -> int:
    args = sys.argv[1:] if argv is None else argv
    if len(args) != 2:
        print("usage: python tools/earlier_export.py ARTIFACTS OUT", file=sys.stderr)
        return 2
    if Path(args[1]).exists() and any(Path(args[1]).iterdir()):
        print(f"{args[1]} exists and is not empty; give a new directory", file=sys.stderr)
        return 2
    print(f"written {write(Path(args[0]), Path(args[1]))}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
