"""The programs: train-and-export one domain, and the whole pipeline (``python -m training all``)."""

from __future__ import annotations

import json
import os
import time
from dataclasses import asdict
from pathlib import Path

import numpy as np

from training import presets
from training.config import TrainConfig
from training.data import Pairs, make_pairs, split
from nudge.manifest import load as load_manifest
from training.export import export
from training.train import RunResult, train

RECORDING = "training.rrd"
"""The run's Rerun recording, written beside its exported artifacts."""
GENERALIZATION = "generalization.json"
"""The leave-one-family-out summary, in the artifact directory (results.md embeds it when present)."""
REPORT = "report"
"""``out_dir/report/``: the run's results.md and figures/. Nothing outside ``out_dir`` is written by a run:
the tracked docs/ change only through :func:`publish` (``python -m training report --docs docs``)."""
PUBLISHED = ("results.md", GENERALIZATION)
"""What :func:`publish` copies into the docs directory, beside every figure."""


def export_dir(out_dir: Path, cfg: TrainConfig) -> Path:
    """Where a run is exported: ``out_dir/<domain>/`` for the better protocol (what the service serves),
    ``out_dir/paper/<domain>/`` for the paper's."""
    return Path(out_dir) / ("paper" if cfg.protocol == "paper" else "") / cfg.domain


def data_for(cfg: TrainConfig) -> tuple[Pairs, Pairs]:
    """Generate a config's pairs and split them; seeded by ``cfg.seed`` and nothing else."""
    rng = np.random.default_rng([cfg.seed, 0])
    pairs = make_pairs(cfg.domain, cfg.protocol, cfg.trajectories, rng, group_size=cfg.group_size,
                       behaviours=cfg.behaviours, progress=cfg.progress)
    return split(pairs, cfg.val_fraction, np.random.default_rng([cfg.seed, 1]))


def data_and_train(cfg: TrainConfig, recording: Path, run_name: str) -> tuple[RunResult, Pairs, Pairs]:
    """One pipeline job: make the config's data, train on it. The data time goes into ``result.pairs``."""
    t = time.perf_counter()
    train_pairs, val_pairs = data_for(cfg)
    data_seconds = time.perf_counter() - t
    result = train(cfg, train_pairs, val_pairs, recording=recording, run_name=run_name)
    result.pairs["data_seconds"] = round(data_seconds, 2)
    return result, train_pairs, val_pairs


def train_and_export(cfg: TrainConfig, directory: Path, data: tuple[Pairs, Pairs] | None = None,
                     extra_metrics: dict | None = None) -> RunResult:
    """Train ``cfg``, record the run to ``directory/training.rrd`` and export the best checkpoint there."""
    directory = Path(directory)
    data = data if data is not None else data_for(cfg)
    result = train(cfg, *data, recording=directory / RECORDING, run_name=f"{cfg.domain}-{cfg.protocol}")
    export_run(result, directory, data, extra_metrics)
    return result


def export_run(result: RunResult, directory: Path, data: tuple[Pairs, Pairs], extra_metrics: dict | None = None
               ) -> Path:
    """Export a run's best checkpoint with its config, pair counts, time and metrics in the manifest."""
    cfg = result.config
    train_pairs, val_pairs = data
    return export(result.model, directory, domain_name=cfg.domain,
                  training={"config": cfg.to_json(), "best_step": result.best_step, **result.pairs,
                            "seconds": round(result.seconds, 2)},
                  metrics={**result.metrics, **(extra_metrics or {})},
                  train_trajectories=train_pairs.trajectories[train_pairs.used_trajectories()],
                  validation_trajectories=val_pairs.trajectories[val_pairs.used_trajectories()],
                  validation_pairs=val_pairs, seed=cfg.seed)


def build_artifacts(out_dir: Path, domains=("reacher", "nav2d"), preset: str = "tiny",
                    seed: int = 0, text: bool = False) -> dict[str, Path]:
    """Generate data, train (better protocol) and export each domain into ``out_dir/<domain>/``; with
    ``text``, the sentence encoder into ``out_dir/text/`` too."""
    out_dir = Path(out_dir)
    paths = {}
    if text:
        from training.text.export import export_text
        paths["text"] = export_text(out_dir)
    for domain in domains:
        cfg = presets.config(preset, domain, "grouped", seed=seed, progress=False)
        paths[domain] = export_dir(out_dir, cfg)
        train_and_export(cfg, paths[domain])
    return paths


def _slug(name: str) -> str:
    return name.lower().replace(" ", "_")


def run_all(out_dir: Path, docs_dir: Path | None = None, preset: str = "full", seed: int = 0, workers: int = 2,
            progress: bool = True) -> dict:
    """The default pipeline: data for both domains, the better protocol trained and exported to
    ``out_dir/<domain>/``, the paper protocol on both domains, the nav2d ablation, figures and
    ``results.md`` in ``out_dir/report/`` (and published to ``docs_dir`` when given). Returns the summary it
    also writes to ``out_dir/summary.json``."""
    from training import ablation, jobs
    from training.evaluate import paper as evaluation
    from training.report import figures, results as report

    out_dir = Path(out_dir)
    report_dir = out_dir / REPORT
    # the machine is shared: the 1-minute load average at the start says how busy it was
    load_at_start = round(os.getloadavg()[0], 2)
    stages: dict[str, float] = {}
    clock = time.perf_counter()

    def stage(name: str) -> None:
        nonlocal clock
        now = time.perf_counter()
        stages[name] = round(now - clock, 2)
        clock = now

    main = {(d, p): presets.config(preset, d, p, seed=seed, progress=progress)
            for d in ("nav2d", "reacher") for p in ("grouped", "paper")}
    rows = ablation.configs(preset, seed, progress)
    # the ablation's full row is exactly the nav2d paper-protocol run: train it once
    assert rows["Full model"] == main[("nav2d", "paper")]

    runs: dict[str, tuple[TrainConfig, Path]] = {
        f"{d}/{p}": (main[(d, p)], export_dir(out_dir, main[(d, p)]))
        for p in ("grouped", "paper") for d in ("nav2d", "reacher")}
    for name, cfg in rows.items():
        if name != "Full model":
            runs[f"ablation/{_slug(name)}"] = (cfg, out_dir / "ablation" / _slug(name))
    # each job makes its own data (seeded by its config alone, so runs that share a protocol share data)
    # and trains on it: no stage waits for all data sets, and the longest run starts first. The free-text
    # reader's sentence encoder needs none of the trained models: it is the last job, on the first free worker
    from training.text.export import export_text
    work = [(data_and_train, (cfg, d / RECORDING, name)) for name, (cfg, d) in runs.items()]
    *done, (_, text_seconds) = jobs.run([*work, (export_text, (out_dir,))], workers)
    results = {name: r for name, ((r, _, _), _) in zip(runs, done)}
    data = {name: (tr, va) for name, ((_, tr, va), _) in zip(runs, done)}
    job_times = {name: {"data": r.pairs["data_seconds"], "train": round(r.seconds, 2)} for name, r in results.items()}
    stage("data+training, text encoder")

    extra: dict[str, dict] = {}
    extrapolation = {}
    for key in ("nav2d/grouped", "nav2d/paper"):
        extra[key] = {"val_mean_path_mse": evaluation.nav2d_mean_path_mse(data[key][1])}
    for key in ("reacher/grouped", "reacher/paper"):
        ex = evaluation.reacher_extrapolation(results[key].model, data[key][1])
        extrapolation[key] = ex
        extra[key] = {"extrapolation_right_final_x": ex["final_x"], "extrapolation_right_monotonic": ex["monotonic"]}
    familiarity = {}
    for key in ("nav2d/grouped", "reacher/grouped", "nav2d/paper", "reacher/paper"):
        directory = export_run(results[key], runs[key][1], data[key], extra[key])
        familiarity[key] = load_manifest(directory, verify_files=False).familiarity
    stage("evaluate+export")

    # the exported models on behaviour they were not trained on (the leave-one-family-out matrix, which
    # trains a model per family, is `python -m training generalization`)
    from training.evaluate import generalization as gen
    budget = gen.BUDGETS["tiny" if preset == "tiny" else "pipeline"]
    behaviour = {"all_families": gen.all_family_scores(results["reacher/grouped"].model, seed, budget),
                 "gymnasium": gen.gymnasium_scores(results["reacher/grouped"].model, seed, budget),
                 "walk_styles": gen.walk_style_scores(results["nav2d/grouped"].model, seed, budget),
                 "budget": asdict(budget)}
    lofo = out_dir / GENERALIZATION
    if lofo.is_file():
        behaviour["leave_one_out_file"] = json.loads(lofo.read_text())
    stage("generalization")

    table = [ablation.row("Full model", results["nav2d/paper"].history)]
    table += [ablation.row(n, results[f"ablation/{_slug(n)}"].history) for n in rows if n != "Full model"]
    fig_dir = report_dir / "figures"
    fig_dir.mkdir(parents=True, exist_ok=True)
    nav = {k: (results[k].model, data[k][1]) for k in ("nav2d/grouped", "nav2d/paper")}
    figs = [
        figures.nav2d_predictions({"grouped": nav["nav2d/grouped"], "paper": nav["nav2d/paper"]},
                                  fig_dir / "fig3_nav2d_predictions.png"),
        figures.nav2d_descriptions(*nav["nav2d/grouped"], fig_dir / "fig4_nav2d_descriptions_grouped.png"),
        figures.nav2d_descriptions(*nav["nav2d/paper"], fig_dir / "fig4_nav2d_descriptions_paper.png"),
        figures.nav2d_generalization(*nav["nav2d/grouped"], fig_dir / "fig5_nav2d_generalization.png"),
        figures.reacher_extrapolation({"grouped": extrapolation["reacher/grouped"],
                                       "paper": extrapolation["reacher/paper"]},
                                      fig_dir / "fig6_reacher_extrapolation.png"),
        figures.ablation_curves({"Full model": results["nav2d/paper"].history,
                                 **{n: results[f"ablation/{_slug(n)}"].history for n in rows if n != "Full model"}},
                                fig_dir / "ablation_curves.png"),
    ]
    stage("figures")

    summary = {
        "preset": preset, "seed": seed, "workers": workers, "load_at_start": load_at_start,
        "runs": {k: {"config": r.config.to_json(), "metrics": {**r.metrics, **extra.get(k, {})},
                     "best_step": r.best_step, "seconds": round(r.seconds, 2), **r.pairs}
                 for k, r in results.items()},
        "ablation": [asdict(r) for r in table],
        "extrapolation": {k: {kk: (np.asarray(v).tolist() if isinstance(v, np.ndarray) else v) for kk, v in ex.items()}
                          for k, ex in extrapolation.items()},
        "figures": [str(f.relative_to(report_dir)) for f in figs],
        "behaviour": behaviour,
        "familiarity": familiarity,
        "stages": stages,
        "jobs": job_times,
        "text_encoder_seconds": round(text_seconds, 2),
    }
    report.write(report_dir / "results.md", summary)
    stage("report")
    summary["stages"] = stages
    summary["total_seconds"] = round(sum(stages.values()), 2)
    out_dir.mkdir(parents=True, exist_ok=True)
    (out_dir / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    if docs_dir is not None:
        publish(out_dir, docs_dir)
    return summary


def publish(out_dir: Path, docs_dir: Path) -> list[Path]:
    """``python -m training report --docs DOCS``: results.md rendered again from ``out_dir/summary.json``
    (and the generalization matrix, when there is one), then copied with the run's figures into
    ``docs_dir``. The one way generated docs get into the repository. Returns the files written."""
    import shutil

    from training.report import results as report

    out_dir, docs_dir = Path(out_dir), Path(docs_dir)
    summary_path = out_dir / "summary.json"
    if not summary_path.is_file():
        raise FileNotFoundError(f"{summary_path} does not exist; run `python -m training all --out {out_dir}` first")
    summary = json.loads(summary_path.read_text())
    lofo = out_dir / GENERALIZATION
    if lofo.is_file():
        summary.setdefault("behaviour", {})["leave_one_out_file"] = json.loads(lofo.read_text())
    report_dir = out_dir / REPORT
    report.write(report_dir / "results.md", summary)
    (docs_dir / "figures").mkdir(parents=True, exist_ok=True)
    written = []
    for name in summary["figures"]:
        written.append(Path(shutil.copyfile(report_dir / name, docs_dir / name)))
    for name, source in (("results.md", report_dir / "results.md"), (GENERALIZATION, lofo)):
        if source.is_file():
            written.append(Path(shutil.copyfile(source, docs_dir / name)))
    return written


def run_one(cfg: TrainConfig, out_dir: Path) -> tuple[RunResult, Path]:
    """One training run (``python -m training train``), exported to ``out_dir/<domain>/``."""
    directory = export_dir(out_dir, cfg)
    return train_and_export(cfg, directory), directory


def run_generalization(out_dir: Path, docs_dir: Path | None = None, preset: str = "full", seed: int = 0,
                       workers: int = 2, progress: bool = True, before_models: Path | None = None) -> dict:
    """The leave-one-family-out matrix (``python -m training generalization``): one reacher run per family,
    trained without it; written to ``out_dir/generalization.json`` (and into ``out_dir/report/results.md``
    when ``out_dir`` holds the main run's summary; both published to ``docs_dir`` when given) and returned.
    The exported reacher model in ``out_dir`` (when there is one) and the one in ``before_models`` (when
    given) are scored on the unseen families too."""
    from training import jobs
    from training.data.reacher import DEFAULT
    from training.evaluate import generalization as gen

    t = time.perf_counter()
    budget = gen.BUDGETS["tiny" if preset == "tiny" else "matrix"]
    # every row trains on the exported config's data less its family: generated once, not once per row
    data = data_for(presets.config(preset, "reacher", "grouped", seed=seed, progress=progress))
    done = jobs.run([(gen.leave_one_out_job, (gen.held_out_config(preset, f, seed, progress), f, budget, data))
                     for f in DEFAULT] + [(gen.before_job, (gen.before_config(preset, seed, progress), budget))],
                    workers)
    rows = [r for r, _ in done]
    summary = {"preset": preset, "seed": seed, "workers": workers, "budget": asdict(budget),
               "leave_one_out": rows[:-1], "before": rows[-1]}
    if (Path(out_dir) / "reacher" / "manifest.json").is_file():
        summary["unseen"] = gen.unseen_scores(Path(out_dir) / "reacher")
    if before_models is not None:
        summary["unseen_before"] = gen.unseen_scores(Path(before_models) / "reacher")
    summary["seconds"] = round(time.perf_counter() - t, 1)
    Path(out_dir).mkdir(parents=True, exist_ok=True)
    (Path(out_dir) / GENERALIZATION).write_text(json.dumps(summary, indent=2) + "\n")
    # results.md embeds the matrix: write it again from the main run's summary, when there is one
    main_run = Path(out_dir) / "summary.json"
    if main_run.is_file():
        from training.report import results as report
        run = json.loads(main_run.read_text())
        run.setdefault("behaviour", {})["leave_one_out_file"] = summary
        report.write(Path(out_dir) / REPORT / "results.md", run)
    if docs_dir is not None:
        if main_run.is_file():
            publish(out_dir, docs_dir)
        else:  # no main run to render results.md from: the matrix alone
            Path(docs_dir).mkdir(parents=True, exist_ok=True)
            (Path(docs_dir) / GENERALIZATION).write_text(json.dumps(summary, indent=2) + "\n")
    return summary


def run_ablation(out_dir: Path, preset: str = "full", seed: int = 0, workers: int = 2, progress: bool = True,
                 docs_dir: Path | None = None) -> str:
    """Table 1 alone (``python -m training ablation``): six runs, the table written to
    ``out_dir/ablation/ablation.md`` (and to ``docs_dir/ablation_<preset>.md`` when given) and returned."""
    from training import ablation, jobs

    rows = ablation.configs(preset, seed, progress)
    data = data_for(rows["Full model"])  # every row reads the same data: rows differ only in their loss terms
    base = Path(out_dir) / "ablation"
    results = jobs.run([(train, (cfg, *data, base / _slug(n) / RECORDING, n)) for n, cfg in rows.items()], workers)
    table = ablation.markdown([ablation.row(n, r.history) for n, (r, _) in zip(rows, results)])
    base.mkdir(parents=True, exist_ok=True)
    (base / "ablation.md").write_text(table)
    if docs_dir is not None:
        cfg = rows["Full model"]
        Path(docs_dir).mkdir(parents=True, exist_ok=True)
        (Path(docs_dir) / f"ablation_{preset}.md").write_text(
            f"# Ablation (paper Table 1), nav2d, paper protocol, preset `{preset}`\n\n"
            f"Generated by `python -m training ablation --preset {preset} --seed {seed} --docs {docs_dir}` "
            f"(do not edit by hand): {cfg.epochs} epochs of batch {cfg.batch_size} at lr {cfg.lr:g}, "
            f"{cfg.trajectories} trajectories, {len(data[0])} / {len(data[1])} pairs. Columns as in results.md."
            f"\n\n{table}")
    return table


def show(out_dir: Path) -> str:
    """The metrics of the exported models in ``out_dir`` (``python -m training show``)."""
    from nudge.domains import DOMAINS
    from nudge.manifest import load

    lines = []
    for name in DOMAINS:
        m = load(Path(out_dir) / name)
        shown = {k: v for k, v in m.metrics.items() if k in
                 ("val_pred_mse", "val_desc_ce", "val_desc_accuracy", "val_mean_path_mse",
                  "extrapolation_right_monotonic")}
        lines.append(f"{name} ({m.model_version}): " + ", ".join(
            f"{k}={v:.5g}" if isinstance(v, float) else f"{k}={v}" for k, v in shown.items()))
    return "\n".join(lines)
