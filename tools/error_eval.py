"""How well an exported reacher model's error predictor foresees wrong answers on the unseen behaviour
families (:mod:`training.data.reacher_unseen`: no training run saw them), per family, beside the
familiarity flag the service had before it.

    python -m tools.error_eval --models artifacts                 # the export's own error_predictor.npz
    python -m tools.error_eval --models artifacts --recalibrate   # fit it again, as export does
    python -m tools.error_eval --models artifacts --json out.json --markdown out.md

``--recalibrate`` regenerates the export's data from the config in its manifest (seeded: the same pairs),
answers its validation pairs and calibrates the predictor on them as :func:`training.export.export` does;
for a model exported before the predictor existed, or to check the shipped file against a fresh fit.
Every answer is the service's: Describe and the anchored Adjust, executed and judged
(:func:`training.evaluate.error_prediction.answers`).
"""

from __future__ import annotations

import argparse
import json
import sys
from dataclasses import dataclass
from pathlib import Path

from nudge.domains import REACHER


@dataclass(frozen=True)
class Config:
    """What one evaluation reads and writes."""
    # the artifact directory holding reacher/ (as the service reads it)
    models: Path
    # fit the predictor on the model's validation answers instead of loading error_predictor.npz
    recalibrate: bool = False
    # fresh groups per unseen family (17 pairs each)
    groups: int = 9
    # most pairs scored per family
    limit: int = 150
    # seed of the unseen families' groups
    seed: int = 0
    # where to write the evaluation as JSON; None: not written
    json_path: Path | None = None
    # where to write the tables as markdown; None: not written
    markdown_path: Path | None = None

    def __post_init__(self):
        if not (Path(self.models) / "reacher" / "manifest.json").is_file():
            raise ValueError(f"models is {self.models}; expected a directory holding reacher/manifest.json")
        if self.groups < 1 or self.limit < 1:
            raise ValueError(f"groups is {self.groups} and limit {self.limit}; expected both >= 1")


class _Graph:
    """One exported graph, tensor in, tensor out (the interface training's evaluations call)."""

    def __init__(self, path: Path, spec: dict):
        import onnxruntime as ort

        self.session = ort.InferenceSession(str(path), providers=["CPUExecutionProvider"])
        self.input, self.output = spec["inputs"][0]["name"], spec["outputs"][0]["name"]

    def __call__(self, x):
        import numpy as np
        import torch

        x = np.ascontiguousarray(x.detach().numpy() if isinstance(x, torch.Tensor) else x, np.float32)
        return torch.from_numpy(self.session.run([self.output], {self.input: x})[0])


class _Exported:
    """The four graphs of an export, read from its manifest's JSON (a model exported before the error
    predictor has no entry for it, which :func:`nudge.manifest.load` refuses to serve)."""

    def __init__(self, directory: Path):
        self.manifest = json.loads((directory / "manifest.json").read_text())
        for name, spec in self.manifest["graphs"].items():
            setattr(self, name, _Graph(directory / spec["file"], spec))


def _validation_pairs(manifest: dict):
    from training.config import TrainConfig
    from training.pipeline import data_for

    c = {k: tuple(v) if isinstance(v, list) else v for k, v in manifest["training"]["config"].items()}
    return data_for(TrainConfig(**{**c, "progress": False}))[1]


def evaluate(cfg: Config) -> dict:
    """-> {"model_version", "calibration" (recalibrated only), "unseen": family -> evaluate(...)}."""
    from nudge.error_prediction import ERROR_PREDICTOR, ErrorPredictor
    from nudge.familiarity import FAMILIARITY, Calibration
    from training.data.reacher_unseen import UNSEEN, unseen_pairs
    from training.evaluate import error_prediction as ep

    directory = Path(cfg.models) / "reacher"
    model = _Exported(directory)
    calibration = Calibration.load(directory / FAMILIARITY, state_dim=REACHER.layout.state_dim,
                                   embedding_dim=int(model.manifest["embedding_dim"]))
    out = {"model_version": model.manifest["model_version"]}
    if cfg.recalibrate:
        predictor, out["calibration"] = ep.calibrate(ep.answers(model, "reacher", calibration,
                                                                _validation_pairs(model.manifest)))
    else:
        predictor = ErrorPredictor.load(directory / ERROR_PREDICTOR)
    out["unseen"] = {f: ep.evaluate(predictor, ep.answers(model, "reacher", calibration,
                                                          unseen_pairs(f, cfg.groups, cfg.seed), limit=cfg.limit,
                                                          seed=cfg.seed))
                     for f in UNSEEN}
    return out


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m tools.error_eval", description=__doc__.split("\n\n")[0])
    p.add_argument("--models", type=Path, default=Path("artifacts"))
    p.add_argument("--recalibrate", action="store_true")
    p.add_argument("--groups", type=int, default=9)
    p.add_argument("--limit", type=int, default=150)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--json", type=Path, dest="json_path")
    p.add_argument("--markdown", type=Path, dest="markdown_path")
    a = p.parse_args(argv)
    try:
        cfg = Config(a.models, a.recalibrate, a.groups, a.limit, a.seed, a.json_path, a.markdown_path)
    except ValueError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    from training.evaluate.error_prediction import calibration_markdown, markdown

    result = evaluate(cfg)
    shown = " ".join(sys.argv[1:] if argv is None else argv)
    text = (f"# Error prediction on unseen reacher behaviour\n\nMade by `python -m tools.error_eval {shown}` "
            f"(do not edit by hand) on {result['model_version']}: each unseen family's Describe and Adjust answers, "
            "scored by the error predictor (`nudge/error_prediction.py`, calibrated on the model's validation "
            "answers: the training families, unseen starts) and by the familiarity flag the service had before it. "
            "*Wrong and not flagged* is a share of all that row's answers.\n"
            + markdown(result["unseen"], "unseen family"))
    if "calibration" in result:
        text += "\n" + calibration_markdown({"reacher (recalibrated)": result["calibration"]})
    print(text)
    if cfg.json_path is not None:
        cfg.json_path.write_text(json.dumps(result, indent=2) + "\n")
    if cfg.markdown_path is not None:
        cfg.markdown_path.write_text(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
