"""Recordings: files read back with rerun.chunk.RrdReader, `rerun rrd verify`, bounded threads."""

from __future__ import annotations

import shutil
import subprocess
import sys
import threading
from collections import defaultdict
from pathlib import Path

import numpy as np
import pytest
from rerun.chunk import RrdReader

from nudge import manifest as mf
from nudge.domains import NAV2D, REACHER
from nudge.errors import ArtifactError, InvalidInput, UnknownDomain
from service.recording.context import EmbeddingContext
from service.recording.errors import RecorderClosed
from service.recording.recorder import Recorder
from tools.synthetic_recordings import call, random_trajectory
from service.recording.streams import os_threads

D = 8


def rerun_cli() -> str:
    exe = Path(sys.executable).with_name("rerun")
    found = str(exe) if exe.is_file() else shutil.which("rerun")
    assert found, "the rerun CLI (installed with rerun-sdk) is needed to verify recordings"
    return found


def context(rng, n=40) -> EmbeddingContext:
    return EmbeddingContext(mean=rng.normal(size=D), components=rng.normal(size=(3, D)), points=rng.normal(size=(n, 3)))


@pytest.fixture
def rng():
    return np.random.default_rng(0)


@pytest.fixture
def recorder(tmp_path, rng):
    r = Recorder(tmp_path / "recordings", {"reacher": context(rng), "nav2d": context(rng)})
    yield r
    r.close()


def read(path: Path):
    """{entity: rows} of the recording store, the blueprint's view classes, and a column reader."""
    reader = RrdReader(path)
    assert len(reader.recordings()) == 1 and len(reader.blueprints()) == 1
    rows, batches = defaultdict(int), defaultdict(list)
    for c in reader.stream().to_chunks():
        rows[c.entity_path] += c.num_rows
        batches[c.entity_path].append(c.to_record_batch())
    views = []
    for c in reader.stream(store=reader.blueprints()[0]).to_chunks():
        rb = c.to_record_batch()
        if "ViewBlueprint:class_identifier" in rb.schema.names:
            views += [v[0] if isinstance(v, list) else v for v in rb.column("ViewBlueprint:class_identifier").to_pylist()]

    def column(entity: str, component: str) -> list:
        return [v for rb in batches[entity] for v in rb.column(component).to_pylist()]

    # entity -> its component column names
    column.names = {e: {n for rb in bs for n in rb.schema.names} for e, bs in batches.items()}
    return dict(rows), sorted(views), column


def verify(*paths: Path) -> None:
    out = subprocess.run([rerun_cli(), "rrd", "verify", *map(str, paths)], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr


# --- EmbeddingContext ----------------------------------------------------------------------------------

def test_project_is_the_fixed_affine_view(rng):
    ctx = context(rng)
    z = rng.normal(size=(5, D))
    np.testing.assert_allclose(ctx.project(z), (z - ctx.mean) @ ctx.components.T, rtol=1e-5, atol=1e-5)
    assert ctx.project(z[0]).shape == (3,)
    v = rng.normal(size=D)
    np.testing.assert_allclose(ctx.project_vector(z[0], v), ctx.components @ v, rtol=1e-4, atol=1e-4)
    with pytest.raises(InvalidInput, match=r"expected \(\.\.\., 8\)"):
        ctx.project(np.zeros(D + 1))


def test_context_from_artifacts(tmp_path, rng):
    m = mf.Manifest(domain="reacher", layout=REACHER.layout, vocab=REACHER.vocab, embedding_dim=D,
                    graphs=mf.expected_graphs(REACHER.layout, REACHER.vocab, D),
                    projection={"mean": rng.normal(size=D).tolist(), "components": rng.normal(size=(3, D)).tolist()},
                    training={}, metrics={})
    np.save(tmp_path / mf.CONTEXT_POINTS, rng.normal(size=(10, 3)).astype(np.float32))
    ctx = EmbeddingContext.from_artifacts(m, tmp_path)
    assert ctx.points.shape == (10, 3) and ctx.dim == D and ctx.mean.dtype == np.float32
    np.save(tmp_path / mf.CONTEXT_POINTS, np.array([{"a": 1}], dtype=object))  # a pickle: refused
    with pytest.raises(ArtifactError, match="not a readable .npy"):
        EmbeddingContext.from_artifacts(m, tmp_path)
    np.save(tmp_path / mf.CONTEXT_POINTS, np.zeros((10, 2), np.float32))
    with pytest.raises(ArtifactError, match=r"expected \(n, 3\)"):
        EmbeddingContext.from_artifacts(m, tmp_path)
    m.embedding_dim = D + 1
    np.save(tmp_path / mf.CONTEXT_POINTS, np.zeros((10, 3), np.float32))
    with pytest.raises(ArtifactError, match="embedding_dim"):
        EmbeddingContext.from_artifacts(m, tmp_path)


def test_context_rejects_mismatched_projection(rng):
    with pytest.raises(ArtifactError, match=r"expected \(3, 8\)"):
        EmbeddingContext(mean=np.zeros(D), components=np.zeros((2, D)), points=np.zeros((4, 3)))


# --- what the files hold -------------------------------------------------------------------------------

def test_adjust_reacher_recording(recorder, rng):
    original, adjusted, realized = (random_trajectory(rng, REACHER) for _ in range(3))
    path = recorder.adjust(domain=REACHER, original=original, adjusted=adjusted, realized=realized,
                           point_before=rng.normal(size=D), point_after=rng.normal(size=D),
                           feedback_vector=rng.normal(size=D), feedback_text="reach higher",
                           words=("none", "up"), summary="fingertip moved 4.8 cm: passed")
    assert path.parent == recorder.directory and path.name.startswith("adjust-reacher-") and path.suffix == ".rrd"
    verify(path)
    rows, views, column = read(path)
    T = REACHER.layout.length
    for name in ("original", "adjusted", "realized"):
        assert rows[f"/plane/{name}/path"] == 1
        assert rows[f"/plane/{name}/position"] == T
        assert rows[f"/plane/{name}/arm"] == T
    positions = np.array([p[0] for p in column("/plane/adjusted/position", "Points2D:positions")])
    np.testing.assert_allclose(positions, REACHER.plane_path(adjusted), atol=1e-6)
    arm = np.array(column("/plane/original/arm", "LineStrips2D:strips")[-1][0])  # last step: shoulder, elbow, tip
    np.testing.assert_allclose(arm[0], [0, 0])
    np.testing.assert_allclose(np.linalg.norm(arm[1] - arm[0]), 0.1, rtol=1e-5)
    np.testing.assert_allclose(arm[2], REACHER.plane_path(original)[-1], atol=1e-6)
    assert rows["/embedding/validation"] == 1 and rows["/embedding/before"] == 1 and rows["/embedding/after"] == 1
    assert rows["/embedding/feedback"] == 1 and rows["/plane/feedback"] == 1
    text = column("/text/request", "TextDocument:text")[0]
    text = text[0] if isinstance(text, list) else text
    assert "reach higher" in text and "| y | up |" in text and "passed" in text
    # the plane; angles, rates and the two tracking errors over time (no torques: no actions came); the arm
    # and the embedding in 3-D; the request
    assert views == sorted(["2D", "3D", "3D", "TextDocument"] + ["TimeSeries"] * 4)
    assert "cm" in text and "plane units" not in text


def test_labels_only_in_the_legend(recorder, rng):
    """Labels drawn on the data overlapped each other ("adjusted" over "realized", "z before" over "z
    after"): the plane has one legend, right of the workspace, and nothing else is labelled but λ."""
    for kind in ("adjust", "describe", "extrapolate"):
        for d in (REACHER, NAV2D):
            rows, _, column = read(call(recorder, kind, d, rng, D))
            labelled = sorted(e for e, names in column.names.items() if any(n.endswith(":labels") for n in names))
            words = [f"/words/{g.name}/{w}" for g in d.vocab.groups for w in ("values", "words")]
            assert labelled == sorted((["/embedding/extrapolated"] if kind == "extrapolate" else [])
                                      + ["/plane/axes/titles", "/plane/axes/values", "/plane/legend"]
                                      + (words if kind == "describe" else []))
            legend = column("/plane/legend", "Points2D:positions")
            x = np.array(legend).reshape(-1, 2)[:, 0]
            assert (x > d.workspace()[:, 0].max()).all(), "the legend sits right of the workspace"


def test_adjust_nav2d_without_verification(recorder, rng):
    path = recorder.adjust(domain="nav2d", original=random_trajectory(rng, NAV2D), adjusted=random_trajectory(rng, NAV2D),
                           realized=None, point_before=rng.normal(size=D), point_after=rng.normal(size=D),
                           feedback_vector=rng.normal(size=D), feedback_text="move 2 left",
                           words=(("x", "left_2"), ("y", "none")), summary=None)
    verify(path)
    rows, _, column = read(path)
    assert rows["/plane/original/position"] == NAV2D.layout.length
    assert not any(e.startswith("/plane/realized") for e in rows), "no realized path without verification"
    assert not any(e.endswith("/arm") for e in rows), "nav2d has no arm"
    assert "not verified" in str(column("/text/request", "TextDocument:text")[0])


def test_describe_recording(recorder, rng):
    dist = {g.name: rng.dirichlet(np.ones(len(g.words))) for g in REACHER.vocab.groups}
    path = recorder.describe(domain=REACHER, before=random_trajectory(rng, REACHER), after=random_trajectory(rng, REACHER),
                             point_before=rng.normal(size=D), point_after=rng.normal(size=D), text="move right",
                             distributions=dist, confidence=0.42)
    verify(path)
    rows, views, column = read(path)
    for g in REACHER.vocab.groups:
        bars = column(f"/words/{g.name}/bars", "Boxes2D:half_sizes")
        assert rows[f"/words/{g.name}/bars"] == 1 and len(bars[0]) == len(g.words)
    assert rows["/plane/before/position"] == rows["/plane/after/position"] == REACHER.layout.length
    text = str(column("/text/description", "TextDocument:text")[0])
    assert "move right" in text and "0.420" in text
    assert views.count("2D") == 1 + len(REACHER.vocab.groups) and "3D" in views and "TimeSeries" in views


def test_extrapolate_recording_has_lambda_timeline(recorder, rng):
    lam = np.array([0.0, 0.5, 1.0, 2.0])
    path = recorder.extrapolate(domain=NAV2D, original=random_trajectory(rng, NAV2D), lambdas=lam,
                                trajectories=random_trajectory(rng, NAV2D, 4), realized=[random_trajectory(rng, NAV2D), None, None, None],
                                points=rng.normal(size=(4, D)), point_before=rng.normal(size=D),
                                feedback_vector=rng.normal(size=D), feedback_text="move 3 up",
                                words=("none", "up_3"))
    verify(path)
    rows, views, column = read(path)
    assert rows["/plane/extrapolated/path"] == 4 and rows["/embedding/extrapolated"] == 4
    # the realized path of λ 0 is cleared at the λ values that were not verified
    assert rows["/plane/realized/path"] == 4 and rows["/plane/all_lambdas"] == 1
    assert column("/embedding/extrapolated", "lambda_index") == [0, 1, 2, 3]
    table = column("/text/lambdas", "TextDocument:text")[0]
    table = table[0] if isinstance(table, list) else table
    # every λ is a row of one static table (a text log view cut it off), in the CLI's units
    assert rows["/text/lambdas"] == 1 and "(cells)" in table and table.count("not verified") == 3
    assert [line.split("|")[2].strip() for line in table.splitlines()[2:]] == ["0", "0.5", "1", "2"]
    assert views.count("TextDocument") == 2 and "TextLog" not in views


def test_bad_input_raises_and_leaves_no_file(recorder, rng):
    with pytest.raises(InvalidInput, match=r"expected \(51, 4\)"):
        recorder.adjust(domain=REACHER, original=np.zeros((50, 4)), adjusted=random_trajectory(rng, REACHER), realized=None,
                        point_before=rng.normal(size=D), point_after=rng.normal(size=D), feedback_vector=rng.normal(size=D),
                        feedback_text="move left", words=("left", "none"), summary=None)
    with pytest.raises(InvalidInput, match="not in group 'x'"):
        recorder.adjust(domain=REACHER, original=random_trajectory(rng, REACHER), adjusted=random_trajectory(rng, REACHER),
                        realized=None, point_before=rng.normal(size=D), point_after=rng.normal(size=D),
                        feedback_vector=rng.normal(size=D), feedback_text="move left", words=("sideways", "none"), summary=None)
    with pytest.raises(InvalidInput, match=r"expected \(8,\)|expected \(\.\.\., 8\)"):  # fails inside the file body
        recorder.adjust(domain=REACHER, original=random_trajectory(rng, REACHER), adjusted=random_trajectory(rng, REACHER),
                        realized=None, point_before=np.zeros(3), point_after=rng.normal(size=D),
                        feedback_vector=rng.normal(size=D), feedback_text="move left", words=("left", "none"), summary=None)
    assert list(recorder.directory.iterdir()) == []
    r = Recorder(recorder.directory, {"reacher": recorder.contexts["reacher"]})
    with pytest.raises(UnknownDomain, match="nav2d"):
        call(r, "adjust", NAV2D, rng, D)


def test_closed_recorder_refuses(recorder, rng):
    recorder.close()
    with pytest.raises(RecorderClosed, match="shut down"):
        call(recorder, "describe", REACHER, rng, D)


# --- resources -----------------------------------------------------------------------------------------

def test_threads_stay_bounded_over_many_recordings(recorder, rng):
    kinds = [(k, d) for d in (REACHER, NAV2D) for k in ("adjust", "describe", "extrapolate")]
    for kind, d in kinds:  # warm-up: one blueprint stream per (domain, kind) lives for the process
        call(recorder, kind, d, rng, D)
    before = os_threads()
    paths = [call(recorder, *kinds[i % len(kinds)], rng, D) for i in range(20)]
    grown = os_threads() - before
    # a RecordingStream per file without the workaround keeps 4 threads per file: +80 here (the soak,
    # tools/recording_soak.py, runs hundreds)
    assert grown <= 2, f"{grown} OS threads more after 20 recordings"
    assert len(set(paths)) == 20
    verify(*paths[:6])


@pytest.mark.timeout(60)
def test_concurrent_recordings(recorder, rng):
    """Server pool threads recording at once: no deadlock (rerun's orphan cleanup against another file's
    writer thread), unique names, every file complete."""
    errors, paths = [], []
    lock = threading.Lock()

    def work(seed):
        r = np.random.default_rng(seed)
        try:
            for i in range(3):
                p = call(recorder, ("adjust", "describe", "extrapolate")[i], (REACHER, NAV2D)[seed % 2], r, D)
                with lock:
                    paths.append(p)
        except Exception as e:  # noqa: BLE001 - reported below
            errors.append(e)

    threads = [threading.Thread(target=work, args=(s,)) for s in range(6)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(60)
    assert not errors, errors
    assert len(paths) == len(set(paths)) == 18
    verify(*paths)
    for p in paths[:4]:
        rows, _, _ = read(p)
        assert rows["/embedding/validation"] == 1


def test_a_call_waiting_its_turn_to_write_gives_up_when_the_grace_is_over(tmp_path, rng):
    """Files are written one at a time; a call queued behind another must not outlive the shutdown grace
    (it was cancelled by gRPC instead of answering the documented UNAVAILABLE)."""
    from service.recording.errors import RecordingCutOff

    stopping = threading.Event()
    r = Recorder(tmp_path / "recordings", {"reacher": context(rng), "nav2d": context(rng)}, stopping=stopping)
    try:
        r._write_lock.acquire()  # another call is writing
        stopping.set()
        with pytest.raises(RecordingCutOff):
            call(r, "adjust", REACHER, rng, 8)
        r._write_lock.release()
        stopping.clear()
        assert call(r, "adjust", REACHER, rng, 8).exists()  # the turn, once free, is taken as before
    finally:
        r.close()
