"""manifest.load refuses what the service must not serve, and says why."""

import json

import numpy as np
import pytest

from nudge import manifest as M
from nudge.domains import get_domain
from nudge.errors import ArtifactError


def _export(tmp_path, domain="reacher"):
    d = get_domain(domain)
    graphs = M.expected_graphs(d.layout, d.vocab, 32)
    for g in graphs.values():
        (tmp_path / g.file).write_bytes(b"not really onnx " + g.file.encode())
    np.save(tmp_path / M.CONTEXT_POINTS, np.zeros((4, 3), np.float32))
    (tmp_path / M.FAMILIARITY).write_bytes(b"not really an npz")
    (tmp_path / M.ERROR_PREDICTOR).write_bytes(b"not really an npz either")
    m = M.Manifest(domain=d.name, layout=d.layout, vocab=d.vocab, embedding_dim=32, graphs=graphs,
                   projection={"mean": [0.0] * 32, "components": [[0.0] * 32] * 3},
                   training={"seed": 0}, metrics={"val_pred_mse": 0.1}, examples=list(d.examples),
                   familiarity={"threshold_percentile": 97.5, "reconstruction_threshold": 0.1,
                                "nearest_threshold": 0.5, "consistency_threshold": 0.01,
                                "error_prediction": {"describe": {"threshold": 0.3}, "adjust": {"threshold": 0.4}}})
    m.write(tmp_path)
    return m


def test_round_trip(tmp_path):
    m = _export(tmp_path)
    back = M.load(tmp_path)
    assert back.graphs == m.graphs and back.vocab == m.vocab and back.layout == m.layout
    assert back.model_version == m.model_version and back.model_version.startswith("reacher-")
    assert set(back.files) == {g.file for g in m.graphs.values()} | {M.CONTEXT_POINTS, M.FAMILIARITY,
                                                                             M.ERROR_PREDICTOR}


def test_familiarity_thresholds_are_required(tmp_path):
    _export(tmp_path)
    path = tmp_path / M.MANIFEST
    d = json.loads(path.read_text())
    del d["familiarity"]["nearest_threshold"]
    path.write_text(json.dumps(d))
    with pytest.raises(ArtifactError, match="familiarity .* nearest_threshold"):
        M.load(tmp_path, verify_files=False)


def test_missing_manifest(tmp_path):
    with pytest.raises(ArtifactError, match="no manifest.json .* run the training pipeline"):
        M.load(tmp_path)


def test_corrupt_file_is_caught(tmp_path):
    _export(tmp_path)
    (tmp_path / "feedback_decoder.onnx").write_bytes(b"tampered")
    with pytest.raises(ArtifactError, match="feedback_decoder.onnx does not match its sha256"):
        M.load(tmp_path)


def test_missing_file_is_caught(tmp_path):
    _export(tmp_path)
    (tmp_path / "trajectory_encoder.onnx").unlink()
    with pytest.raises(ArtifactError, match="trajectory_encoder.onnx is listed in the manifest but missing"):
        M.load(tmp_path)


def test_corrupt_json_and_schema(tmp_path):
    _export(tmp_path)
    path = tmp_path / M.MANIFEST
    d = json.loads(path.read_text())
    path.write_text(json.dumps({**d, "schema_version": 99}))
    with pytest.raises(ArtifactError, match="schema_version 99"):
        M.load(tmp_path)
    path.write_text("{ not json")
    with pytest.raises(ArtifactError, match="not valid JSON"):
        M.load(tmp_path)


def test_mismatched_contract(tmp_path):
    _export(tmp_path)
    path = tmp_path / M.MANIFEST
    d = json.loads(path.read_text())
    d["vocabulary"][0]["words"] = ["left", "right"]
    path.write_text(json.dumps(d))
    with pytest.raises(ArtifactError, match="vocabulary differs"):
        M.load(tmp_path)
    d = json.loads(path.read_text())
    d["vocabulary"] = get_domain("reacher").vocab.to_json()
    d["graphs"]["trajectory_encoder"]["inputs"][0]["name"] = "traj"
    path.write_text(json.dumps(d))
    with pytest.raises(ArtifactError, match="trajectory_encoder interface"):
        M.load(tmp_path)


def test_model_version_covers_the_whole_manifest(tmp_path):
    """An export whose `metrics` were edited was served under the same model_version; then under a new one
    (the file's own version was never compared): now it refuses to load."""
    m = _export(tmp_path)
    before = M.load(tmp_path).model_version
    path = tmp_path / M.MANIFEST
    d = json.loads(path.read_text())
    d["metrics"]["val_pred_mse"] = 0.0001
    path.write_text(json.dumps(d))
    assert before == m.model_version and before.startswith("reacher-")
    with pytest.raises(ArtifactError, match="changed after export"):
        M.load(tmp_path)


def test_a_graph_missing_from_files_refuses_to_load(tmp_path):
    """An .onnx changed and dropped from `files` loaded unchecked."""
    _export(tmp_path)
    path = tmp_path / M.MANIFEST
    d = json.loads(path.read_text())
    del d["files"]["trajectory_decoder.onnx"]
    path.write_text(json.dumps(d))
    (tmp_path / "trajectory_decoder.onnx").write_bytes(b"replaced")
    with pytest.raises(ArtifactError, match="trajectory_decoder.onnx missing from `files`"):
        M.load(tmp_path)


@pytest.mark.parametrize("name", [M.FAMILIARITY, M.CONTEXT_POINTS, "feedback_decoder.onnx"])
def test_every_served_file_must_carry_its_hash(tmp_path, name):
    """A calibration or context file dropped from `files` (and then replaced) would be served unchecked."""
    _export(tmp_path)
    path = tmp_path / M.MANIFEST
    d = json.loads(path.read_text())
    del d["files"][name]
    path.write_text(json.dumps(d))
    (tmp_path / name).write_bytes(b"replaced")
    with pytest.raises(ArtifactError, match=f"{name} missing from `files`"):
        M.load(tmp_path, verify_files=False)


def test_a_replaced_calibration_file_is_caught(tmp_path):
    _export(tmp_path)
    (tmp_path / M.FAMILIARITY).write_bytes(b"another npz")
    with pytest.raises(ArtifactError, match="familiarity.npz does not match its sha256"):
        M.load(tmp_path)
    assert M.load(tmp_path, verify_files=False).domain == "reacher"


def test_a_layout_unlike_the_builds_refuses_to_load(tmp_path):
    _export(tmp_path)
    path = tmp_path / M.MANIFEST
    d = json.loads(path.read_text())
    d["layout"] = get_domain("nav2d").layout.to_json()
    path.write_text(json.dumps(d))
    with pytest.raises(ArtifactError, match="the reacher export's trajectory layout differs from this build's"):
        M.load(tmp_path)


def test_a_graph_set_unlike_the_builds_refuses_to_load(tmp_path):
    _export(tmp_path)
    path = tmp_path / M.MANIFEST
    d = json.loads(path.read_text())
    del d["graphs"]["feedback_decoder"]
    path.write_text(json.dumps(d))
    with pytest.raises(ArtifactError, match="has graphs .*expected"):
        M.load(tmp_path)


def test_an_unknown_domain_or_a_malformed_field_is_named(tmp_path):
    _export(tmp_path)
    path = tmp_path / M.MANIFEST
    good = json.loads(path.read_text())
    path.write_text(json.dumps({**good, "domain": "mars"}))
    with pytest.raises(ArtifactError, match="domain 'mars', which this build does not know"):
        M.load(tmp_path)
    path.write_text(json.dumps({k: v for k, v in good.items() if k != "files"}))
    with pytest.raises(ArtifactError, match="missing or has a malformed field"):
        M.load(tmp_path)
    path.write_text(json.dumps({**good, "familiarity": {**good["familiarity"], "nearest_threshold": "0.5"}}))
    with pytest.raises(ArtifactError, match="numeric threshold_percentile, reconstruction_threshold"):
        M.load(tmp_path)


def test_the_graph_interfaces_are_fixed_here():
    d = get_domain("reacher")
    g = M.expected_graphs(d.layout, d.vocab, 32)
    assert list(g) == ["trajectory_encoder", "trajectory_decoder", "feedback_encoder", "feedback_decoder"]
    assert g["trajectory_encoder"] == M.GraphSpec("trajectory_encoder.onnx",
                                                  (M.TensorSpec("trajectory", ("batch", 51, 4)),),
                                                  (M.TensorSpec("point", ("batch", 32)),))
    assert g["feedback_decoder"].outputs == (M.TensorSpec("probabilities", ("batch", 6)),)
    assert g["feedback_encoder"].inputs == (M.TensorSpec("words", ("batch", 6)),)
    assert g["trajectory_decoder"].outputs[0].shape == ("batch", 51, 4)
    assert g["feedback_encoder"].outputs[0].dtype == "float32"


def test_what_the_written_manifest_holds(tmp_path):
    m = _export(tmp_path)
    text = (tmp_path / M.MANIFEST).read_text()
    d = json.loads(text)
    assert d["model_version"] == m.model_version and d["normalization"].startswith("inside the graphs")
    assert text.startswith('{\n  "model_version"') and text.endswith("}\n")  # indented by two, one per line
    assert d["graphs"]["feedback_encoder"]["outputs"] == [{"name": "vector", "shape": ["batch", 32],
                                                           "dtype": "float32"}]


def test_optional_fields_default_to_empty(tmp_path):
    _export(tmp_path)
    path = tmp_path / M.MANIFEST
    d = json.loads(path.read_text())
    for k in ("training", "metrics", "examples"):
        del d[k]
    path.write_text(json.dumps(d))
    # the version is checked apart (an edited manifest is refused under its old version): read the fields only
    m = M.load(tmp_path, verify_version=False)
    assert (m.training, m.metrics, m.examples) == ({}, {}, [])


def test_a_graph_of_another_dtype_or_a_manifest_not_an_object_is_refused(tmp_path):
    _export(tmp_path)
    path = tmp_path / M.MANIFEST
    good = json.loads(path.read_text())
    d = json.loads(path.read_text())
    d["graphs"]["trajectory_decoder"]["outputs"][0]["dtype"] = "float16"
    path.write_text(json.dumps(d))
    with pytest.raises(ArtifactError, match="trajectory_decoder interface"):
        M.load(tmp_path)
    path.write_text(json.dumps([good]))
    with pytest.raises(ArtifactError, match="has schema_version None; this build reads 2"):
        M.load(tmp_path)


def test_refusals_name_the_manifest_and_the_remedy(tmp_path):
    _export(tmp_path)
    path = tmp_path / M.MANIFEST
    with pytest.raises(ArtifactError, match="no manifest.json in .*; run the training pipeline first \\(see README\\)"):
        M.load(tmp_path / "elsewhere")
    (tmp_path / "point.onnx").write_bytes(b"x")
    (tmp_path / M.CONTEXT_POINTS).write_bytes(b"changed")
    with pytest.raises(ArtifactError) as e:
        M.load(tmp_path)
    assert str(path) in str(e.value) and "does not match its sha256" in str(e.value)
    (tmp_path / M.CONTEXT_POINTS).unlink()
    with pytest.raises(ArtifactError) as e:
        M.load(tmp_path)
    assert str(path) in str(e.value) and str(e.value).endswith("re-run the training pipeline")
    d = json.loads(path.read_text())
    del d["files"][M.FAMILIARITY], d["files"][M.CONTEXT_POINTS]
    path.write_text(json.dumps(d))
    with pytest.raises(ArtifactError) as e:
        M.load(tmp_path)
    assert f"{path}: validation_points.npy, familiarity.npz missing from `files`" in str(e.value)
    assert str(e.value).endswith("(every file served must carry its sha256); re-export the model")
    d["domain"] = "mars"
    path.write_text(json.dumps(d))
    with pytest.raises(ArtifactError, match=f"{path} is for domain 'mars'"):
        M.load(tmp_path)


def test_error_predictor_is_required(tmp_path):
    _export(tmp_path)
    path = tmp_path / M.MANIFEST
    d = json.loads(path.read_text())
    del d["files"][M.ERROR_PREDICTOR]
    path.write_text(json.dumps(d))
    with pytest.raises(ArtifactError, match="error_predictor.npz missing from `files`"):
        M.load(tmp_path)


def test_error_prediction_entry_is_required(tmp_path):
    _export(tmp_path)
    path = tmp_path / M.MANIFEST
    d = json.loads(path.read_text())
    d["familiarity"]["error_prediction"] = {"describe": {"threshold": 0.3}}
    path.write_text(json.dumps(d))
    with pytest.raises(ArtifactError, match="error_prediction .*expected describe and adjust"):
        M.load(tmp_path)


def test_a_replaced_error_predictor_is_refused(tmp_path):
    _export(tmp_path)
    (tmp_path / M.ERROR_PREDICTOR).write_bytes(b"something else")
    with pytest.raises(ArtifactError, match="error_predictor.npz does not match its sha256"):
        M.load(tmp_path)


def _export_with_the_fused_graph(tmp_path, name="adjust_v2"):
    """An export with an optional fused Adjust graph beside the four (a stand-in file, as for the four)."""
    m = _export(tmp_path)
    spec = M.optional_graphs(get_domain("reacher").layout, 32)[name]
    m.optional_graphs = {name: spec}
    (tmp_path / spec.file).write_bytes(b"not really a fused graph")
    m.write(tmp_path)
    return m


def test_the_fused_adjust_graph_interface_is_fixed_here():
    d = get_domain("reacher")
    g = M.optional_graphs(d.layout, 32)
    traj, point = ("batch", 51, 4), ("batch", 32)
    inputs = (M.TensorSpec("trajectory", traj, "float32"), M.TensorSpec("vector", point, "float32"))
    first_four = (M.TensorSpec("point", point, "float32"), M.TensorSpec("anchored", traj, "float32"),
                  M.TensorSpec("decoded", traj, "float32"), M.TensorSpec("reconstruction_error", ("batch",), "double"))
    answers = (M.TensorSpec("anchored_point", point, "float32"), M.TensorSpec("decoded_point", point, "float32"))
    # what exports write now, and the graph as exported before it gave E_tau of its answers (still served)
    assert g == {"adjust_v2": M.GraphSpec("adjust_v2.onnx", inputs, first_four + answers),
                 "adjust": M.GraphSpec("adjust.onnx", inputs, first_four)}
    assert M.FUSED_ADJUST == ("adjust_v2", "adjust")  # the order a server looks for them in
    nav = get_domain("nav2d")
    assert M.optional_graphs(nav.layout, 8)["adjust_v2"].inputs[0].shape == ("batch", 61, 2)
    assert M.optional_graphs(nav.layout, 8)["adjust_v2"].inputs[1].shape == ("batch", 8)


def test_the_optional_graph_is_written_hashed_and_read_back(tmp_path):
    m = _export_with_the_fused_graph(tmp_path)
    d = json.loads((tmp_path / M.MANIFEST).read_text())
    assert d["optional_graphs"]["adjust_v2"]["file"] == "adjust_v2.onnx"
    assert d["optional_graphs"]["adjust_v2"]["outputs"][3] == {"name": "reconstruction_error", "shape": ["batch"],
                                                              "dtype": "double"}
    assert d["files"]["adjust_v2.onnx"] == M.sha256(tmp_path / "adjust_v2.onnx")
    back = M.load(tmp_path)
    assert back.optional_graphs == m.optional_graphs
    assert back.optional_graphs["adjust_v2"].outputs[3].dtype == "double"
    # without optional graphs the entry is left out (a build that predates them reads the same file)
    plain = tmp_path / "plain"
    plain.mkdir()
    assert "optional_graphs" not in _export(plain).to_json()


def test_rewriting_keeps_files_other_exporters_added(tmp_path):
    m = _export(tmp_path)
    (tmp_path / "extra.bin").write_bytes(b"added by another exporter")
    m.files["extra.bin"] = "stale"
    m.write(tmp_path)
    assert m.files["extra.bin"] == M.sha256(tmp_path / "extra.bin")
    names = list(json.loads((tmp_path / M.MANIFEST).read_text())["files"])
    assert names[:4] == [g.file for g in m.graphs.values()] and names[-1] == "extra.bin"
    assert len(names) == len(set(names)) == 8


def test_an_optional_graph_missing_from_files_is_refused(tmp_path):
    _export_with_the_fused_graph(tmp_path)
    path = tmp_path / M.MANIFEST
    d = json.loads(path.read_text())
    del d["files"]["adjust_v2.onnx"]
    path.write_text(json.dumps(d))
    with pytest.raises(ArtifactError) as e:
        M.load(tmp_path, verify_version=False)
    assert str(e.value) == f"{path}: optional graph adjust_v2.onnx missing from `files`; re-export the model"


def test_an_optional_graph_of_another_interface_is_refused(tmp_path):
    _export_with_the_fused_graph(tmp_path)
    path = tmp_path / M.MANIFEST
    d = json.loads(path.read_text())
    d["optional_graphs"]["adjust_v2"]["outputs"][3]["dtype"] = "float32"
    path.write_text(json.dumps(d))
    with pytest.raises(ArtifactError) as e:
        M.load(tmp_path)
    message = str(e.value)
    assert message.startswith("the reacher export's optional adjust_v2 interface is GraphSpec(file='adjust_v2.onnx'")
    assert "expected GraphSpec(" in message and message.endswith("; re-export the model")
    assert "dtype='double'" in message.split("expected")[1] and "dtype='double'" not in message.split("expected")[0]


def test_the_fused_graph_of_an_earlier_export_loads_under_its_own_name_and_interface(tmp_path):
    _export_with_the_fused_graph(tmp_path, "adjust")
    assert len(M.load(tmp_path).optional_graphs["adjust"].outputs) == 4
    path = tmp_path / M.MANIFEST
    d = json.loads(path.read_text())
    v2 = M.optional_graphs(get_domain("reacher").layout, 32)["adjust_v2"]
    # the newer interface under the earlier name is neither graph: refused, naming the four outputs expected
    d["optional_graphs"]["adjust"]["outputs"] = [vars(t) | {"shape": list(t.shape)} for t in v2.outputs]
    path.write_text(json.dumps(d))
    expected = r"optional adjust interface is .*anchored_point.*expected GraphSpec\(file='adjust.onnx'"
    with pytest.raises(ArtifactError, match=expected):
        M.load(tmp_path)


def test_an_optional_graph_this_build_does_not_know_is_not_read(tmp_path):
    m = _export_with_the_fused_graph(tmp_path)
    path = tmp_path / M.MANIFEST
    d = json.loads(path.read_text())
    d["optional_graphs"]["later"] = {"file": "adjust_v2.onnx", "inputs": [], "outputs": []}
    path.write_text(json.dumps(d))
    back = M.load(tmp_path)  # the version does not cover the optional graphs
    assert back.model_version == m.model_version and set(back.optional_graphs) == {"adjust_v2", "later"}


def test_an_edited_manifest_names_its_stated_and_hashed_versions(tmp_path):
    m = _export(tmp_path)
    path = tmp_path / M.MANIFEST
    d = json.loads(path.read_text())
    d["metrics"]["val_pred_mse"] = 0.0001
    path.write_text(json.dumps(d))
    with pytest.raises(ArtifactError) as e:
        M.load(tmp_path)
    edited = M.load(tmp_path, verify_version=False).model_version
    assert str(e.value) == (f"{path} states model_version {m.model_version!r}, but its content hashes to {edited!r}: "
                            "the manifest was changed after export (metrics, thresholds, projection, ...); "
                            "re-export the model rather than editing its manifest")


def test_malformed_familiarity_entries_are_refused_with_the_remedy(tmp_path):
    _export(tmp_path)
    path = tmp_path / M.MANIFEST
    d = json.loads(path.read_text())
    d["familiarity"]["error_prediction"]["adjust"]["threshold"] = "high"
    path.write_text(json.dumps(d))
    with pytest.raises(ArtifactError) as e:
        M.load(tmp_path)
    assert str(e.value).endswith("expected describe and adjust entries with a numeric threshold "
                                 "(nudge.error_prediction); re-export the model")
    d["familiarity"]["nearest_threshold"] = None
    path.write_text(json.dumps(d))
    with pytest.raises(ArtifactError) as e:
        M.load(tmp_path)
    assert str(e.value).endswith("expected an object with numeric threshold_percentile, reconstruction_threshold, "
                                 "nearest_threshold, consistency_threshold; re-export the model")


def test_checking_the_version_of_a_manifest_gone_since_names_the_remedy(tmp_path):
    m = _export(tmp_path)
    with pytest.raises(ArtifactError) as e:
        M.check_version(m, tmp_path / "elsewhere")
    assert str(e.value) == f"no manifest.json in {tmp_path / 'elsewhere'}; run the training pipeline first (see README)"
