"""The figures of docs/results.md (paper Figs 3-6 equivalents), drawn from trained models and their data."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import torch  # noqa: E402

from nudge.anchoring import anchor  # noqa: E402
from nudge.domains import get_domain  # noqa: E402
from nudge.domains.reacher.spec import LINK0, LINK1  # noqa: E402
from training.data.pairs import Pairs  # noqa: E402
from training.losses import forward  # noqa: E402
from training.model import JointModel  # noqa: E402
from training.data.tensors import PairTensors  # noqa: E402

NAV2D = get_domain("nav2d")
REACHER = get_domain("reacher")
CELLS = NAV2D.display_scale
"""Plane units -> cells: nav2d figures are drawn in the CLI's units (cells), reacher ones in cm."""
CM = REACHER.display_scale
PROTOCOL_STYLE = {"grouped": {"marker": "o", "ls": "-"}, "paper": {"marker": "^", "ls": "--"}}
"""How the two protocols differ in one plot: marker and line style (colour is left for λ)."""


def _cells_axes(ax) -> None:
    """The arena in cells, with the grid the agent moves on drawn every 5 cells."""
    n = round(CELLS)
    ax.set_xlim(-1, n + 1), ax.set_ylim(-1, n + 1), ax.set_aspect("equal")
    ax.set_xticks(range(0, n + 1, 5)), ax.set_yticks(range(0, n + 1, 5))
    ax.grid(True, color="0.9", lw=0.6)
    ax.set_xlabel("x (cells)"), ax.set_ylabel("y (cells)")


def _grid_steps(path: np.ndarray) -> np.ndarray:
    """A walk on the grid as it moves: each step one axis at a time (x, then y), so a move shows as a
    staircase of cell edges and never as a diagonal the agent cannot take."""
    out = [path[0]]
    for a, b in zip(path[:-1], path[1:]):
        out += [np.array([b[0], a[1]]), b]
    return np.asarray(out)


def _pick(n_pairs: int, k: int, seed: int = 0) -> np.ndarray:
    return np.sort(np.random.default_rng(seed).choice(n_pairs, size=min(k, n_pairs), replace=False))


@torch.no_grad()
def _predict(model: JointModel, pairs: Pairs, idx: np.ndarray):
    t = PairTensors.of(pairs.subset(idx), model.vocab)
    tau1, tau2, words, labels = t.batch(slice(None))
    out = forward(model, tau1, tau2, words)
    predicted = model.standardizer.denormalize(out.predicted).numpy()
    probs = model.feedback_decoder.probabilities(out.logits).numpy()
    return tau1.numpy(), tau2.numpy(), predicted, probs, labels.numpy()


def nav2d_predictions(models: dict[str, tuple[JointModel, Pairs]], path: Path, k: int = 4) -> Path:
    """Fig. 3: D_tau(E_tau(tau_1) + E_l(f)) against the true tau_2 on validation pairs, one row per model.
    The decoder's states are continuous (no grid moves): drawn as they come, in cells."""
    fig, axes = plt.subplots(len(models), k, figsize=(3.2 * k, 3.5 * len(models) + 0.8), squeeze=False)
    for r, (name, (model, pairs)) in enumerate(models.items()):
        idx = _pick(len(pairs), k)
        tau1, tau2, pred, _, labels = _predict(model, pairs, idx)
        path1, path2, path_pred = (NAV2D.plane_path(t) * CELLS for t in (tau1, tau2, pred))  # (k, length, 2)
        for c in range(len(idx)):
            ax = axes[r, c]
            ax.plot(*_grid_steps(path1[c]).T, color="0.6", lw=1.5, label="τ1 (a walk on the grid)")
            ax.plot(*_grid_steps(path2[c]).T, color="tab:blue", lw=2, label="τ2, the true walk")
            ax.plot(*path_pred[c].T, color="tab:red", lw=1.5, ls="--", label="predicted D(E(τ1) + E_l(f))")
            ax.plot(*path1[c, 0], "ko", ms=4, label="start")
            mse = float(((pred[c] - tau2[c]) ** 2).mean())
            ax.set_title(f"{name}: \"{NAV2D.render(tuple(labels[c]))}\"\nMSE {mse:.5f} (arena units²)", fontsize=8)
            _cells_axes(ax)
            ax.tick_params(labelsize=6)
            ax.xaxis.label.set_size(7), ax.yaxis.label.set_size(7)
    handles, names = axes[0, 0].get_legend_handles_labels()
    fig.legend(handles, names, loc="lower center", ncol=len(names), fontsize=8, frameon=False)
    fig.suptitle("Fig. 3 · nav2d: predicted τ2 against the true one (validation pairs; rows: protocols)", fontsize=10)
    fig.tight_layout(rect=(0, 0.05, 1, 0.97))
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def nav2d_descriptions(model: JointModel, pairs: Pairs, path: Path, k: int = 3) -> Path:
    """Fig. 4: D_l(E_tau(tau_2) - E_tau(tau_1)) per word group against the true word, validation pairs."""
    idx = _pick(len(pairs), k, seed=1)
    _, _, _, probs, labels = _predict(model, pairs, idx)
    groups = model.vocab.groups
    fig, axes = plt.subplots(len(idx), len(groups), figsize=(5.5 * len(groups), 2.3 * len(idx)), squeeze=False)
    for r in range(len(idx)):
        guess = tuple(int(probs[r, s].argmax()) for s in model.vocab.slices)
        for j, (g, s) in enumerate(zip(groups, model.vocab.slices)):
            ax = axes[r, j]
            ax.bar(np.arange(len(g.words)), probs[r, s], color="tab:red", label="predicted")
            truth = np.zeros(len(g.words))
            truth[labels[r, j]] = 1.0
            ax.step(np.arange(len(g.words)), truth, where="mid", color="tab:blue", label="true (one-hot)")
            ce = -np.log(max(probs[r, s][labels[r, j]], 1e-12))
            ax.set_title(f"group {g.name}: true {g.words[labels[r, j]]}, predicted {g.words[guess[j]]}, "
                         f"CE {ce:.2f}", fontsize=8)
            ax.set_ylim(0, 1.05)
            ax.set_xticks([0, len(g.words) // 2, len(g.words) - 1],
                          [g.words[0], g.words[len(g.words) // 2], g.words[-1]], fontsize=7)
        axes[r, 0].set_ylabel(f"\"{NAV2D.render(tuple(labels[r]))}\"\n→ \"{NAV2D.render(guess)}\"\nprobability",
                              fontsize=7)
    for ax in axes[-1]:
        ax.set_xlabel("word of the group (cells of movement)", fontsize=7)
    handles, names = axes[0, 0].get_legend_handles_labels()
    fig.legend(handles, names, loc="lower center", ncol=2, fontsize=8, frameon=False)
    fig.suptitle("Fig. 4 · nav2d: D_l(E(τ2) − E(τ1)) per word group against the true word (validation pairs)",
                 fontsize=10)
    fig.tight_layout(rect=(0, 0.05, 1, 0.96))
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


@torch.no_grad()
def nav2d_generalization(model: JointModel, pairs: Pairs, path: Path,
                         texts=("move 8 right", "move 10 up", "move 6 left and 6 down", "stay")) -> Path:
    """Fig. 5: one validation behaviour (an unseen start) adjusted by several feedbacks: left the paper's
    D(E(τ0) + E_l(f)), right what the service returns, anchored at τ0 and walked on the grid."""
    tau0 = pairs.trajectories[pairs.first[_pick(len(pairs), 1, seed=2)[0]]]
    z0 = model.trajectory_encoder(torch.from_numpy(tau0[None]))
    words = torch.from_numpy(NAV2D.vocab.bag_of_words([NAV2D.parse(t) for t in texts]))
    decoded = model.trajectory_decoder(z0 + model.feedback_encoder(words)).numpy()  # (k, T, 2)
    anchored = anchor(NAV2D.layout, tau0, model.trajectory_decoder(z0).numpy()[0], decoded)
    walked = [_grid_steps(NAV2D.plane_path(NAV2D.execute(a).states) * CELLS) for a in anchored]
    path0 = NAV2D.plane_path(tau0) * CELLS  # (length, 2)
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 5))
    for ax, paths, title, style in (
            (ax1, NAV2D.plane_path(decoded) * CELLS, "the paper's D(E(τ0) + E_l(f)): continuous states", "--"),
            (ax2, walked, "served: anchored at τ0, walked on the grid (one-cell moves)", "-")):
        ax.plot(*_grid_steps(path0).T, color="0.4", lw=2.5, label="τ0 (validation, unseen start)")
        for t, d in zip(texts, paths):
            ax.plot(*d.T, lw=1.5, ls=style, label=f'"{t}"')
            ax.plot(*d[-1], "s", ms=4, color=ax.lines[-1].get_color())
        ax.plot(*path0[0], "ko", label="start")
        _cells_axes(ax)
        ax.set_title(title, fontsize=9)
    ax2.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.02, 1.0))
    fig.suptitle("Fig. 5 · nav2d: one behaviour adjusted by four feedbacks", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def reacher_extrapolation(runs: dict[str, dict], path: Path) -> Path:
    """Fig. 6: final fingertip of D_tau(E_tau(tau_0) + lambda E_l("move right")) against lambda, in cm. The
    protocols differ by marker and line style; colour is λ (one colour bar for both)."""
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(12, 5))
    everything = np.concatenate([np.asarray(ex["lambdas_fine"], float) for ex in runs.values()])
    norm = plt.Normalize(everything.min(), everything.max())
    for name, ex in runs.items():
        style = PROTOCOL_STYLE.get(name, {"marker": "s", "ls": ":"})
        fine = np.asarray(ex["final_fine"]) * CM
        ax1.plot(ex["lambdas_fine"], fine[:, 0], color="0.5", lw=1, ls=style["ls"])
        ax1.scatter(ex["lambdas"], np.asarray(ex["final_x"]) * CM, c=ex["lambdas"], cmap="viridis", norm=norm,
                    marker=style["marker"], s=50, edgecolors="k", linewidths=0.6, zorder=3,
                    label=f"{name} protocol (λ = 0..4 {'monotonic' if ex['monotonic'] else 'NOT monotonic'})")
        ax2.plot(fine[:, 0], fine[:, 1], color="0.6", lw=0.8, ls=style["ls"], zorder=1)
        sc = ax2.scatter(fine[:, 0], fine[:, 1], c=ex["lambdas_fine"], cmap="viridis", norm=norm, s=22,
                         marker=style["marker"], edgecolors="k", linewidths=0.3, zorder=2, label=f"{name} protocol")
        ax2.plot(*(np.asarray(ex["start_final"]) * CM), marker=style["marker"], ms=13, color="tab:red",
                 mec="k", ls="none", zorder=3, label=f"{name}: τ0's own final fingertip")
    ax1.set_xlabel("λ (multiple of the feedback vector)"), ax1.set_ylabel("decoded final fingertip x (cm)")
    ax1.axhline(0, color="0.8", lw=0.8)
    ax1.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.13), ncol=1, frameon=False)
    ax1.set_title("final x against λ (right is +x)", fontsize=9)
    reach = (LINK0 + LINK1) * CM
    ax2.add_patch(plt.Circle((0, 0), reach, fill=False, color="0.6", ls=":"))
    ax2.plot(0, 0, "k+")
    lim = reach * 1.15
    ax2.set_aspect("equal"), ax2.set_xlim(-lim, lim), ax2.set_ylim(-lim, lim)
    ax2.set_xlabel("x (cm)"), ax2.set_ylabel("y (cm)")
    ax2.set_title("decoded final fingertip on the plane (dotted circle: the arm's reach)", fontsize=9)
    fig.colorbar(sc, ax=ax2, label="λ")
    ax2.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.13), ncol=2, frameon=False)
    fig.suptitle('Fig. 6 · reacher: extrapolating "move right", z + λ·E_l(f), for both protocols', fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def ablation_curves(histories: dict[str, list[dict]], path: Path) -> Path:
    """Validation MSE and CE over training for each ablation row."""
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4))
    for name, h in histories.items():
        steps = [r["step"] for r in h]
        ax1.plot(steps, [r["val_pred_mse"] for r in h], label=name)
        ax2.plot(steps, [r["val_desc_ce"] for r in h], label=name)
    ax1.set_yscale("log"), ax1.set_xlabel("optimisation step"), ax1.set_ylabel("val_pred_mse (arena units²)")
    ax2.set_xlabel("optimisation step"), ax2.set_ylabel("val_desc_ce (nats, sum over groups)")
    ax1.set_title("prediction error on validation pairs", fontsize=9)
    ax2.set_title("description cross-entropy on validation pairs", fontsize=9)
    ax2.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.02, 1.0))
    fig.suptitle("Ablation (Table 1) · nav2d, paper protocol: validation curves per row", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
