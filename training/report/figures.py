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
from nudge.domains.reacher import LINK0, LINK1  # noqa: E402
from training.data.pairs import Pairs  # noqa: E402
from training.losses import forward  # noqa: E402
from training.model import JointModel  # noqa: E402
from training.data.tensors import PairTensors  # noqa: E402

NAV2D = get_domain("nav2d")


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
    """Fig. 3: D_tau(E_tau(tau_1) + E_l(f)) against the true tau_2 on validation pairs, one row per model."""
    fig, axes = plt.subplots(len(models), k, figsize=(3.2 * k, 3.4 * len(models)), squeeze=False)
    for r, (name, (model, pairs)) in enumerate(models.items()):
        idx = _pick(len(pairs), k)
        tau1, tau2, pred, _, labels = _predict(model, pairs, idx)
        path1, path2, path_pred = (NAV2D.plane_path(t) for t in (tau1, tau2, pred))  # (k, length, 2) each
        for c in range(len(idx)):
            ax = axes[r, c]
            ax.plot(*path1[c].T, color="0.6", lw=1.5, label="τ1")
            ax.plot(*path2[c].T, color="tab:blue", lw=2, label="τ2 (true)")
            ax.plot(*path_pred[c].T, color="tab:red", lw=1.5, ls="--", label="predicted")
            ax.plot(*path1[c, 0], "ko", ms=4)
            mse = float(((pred[c] - tau2[c]) ** 2).mean())
            ax.set_title(f"{name}\n\"{NAV2D.render(tuple(labels[c]))}\"\nMSE {mse:.5f}", fontsize=8)
            ax.set_xlim(-0.05, 1.05), ax.set_ylim(-0.05, 1.05), ax.set_aspect("equal")
            ax.tick_params(labelsize=6)
    axes[0, 0].legend(fontsize=6, loc="lower left")
    fig.tight_layout()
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
        axes[r, 0].set_ylabel(f"\"{NAV2D.render(tuple(labels[r]))}\"\n→ \"{NAV2D.render(guess)}\"", fontsize=7)
    axes[0, 0].legend(fontsize=7)
    fig.tight_layout()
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
    walked = [NAV2D.plane_path(NAV2D.execute(a).states) for a in anchored]
    path0 = NAV2D.plane_path(tau0)  # (length, 2)
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(10, 5))
    for ax, paths, title, style in ((ax1, NAV2D.plane_path(decoded), "the paper's D(E(τ0) + E_l(f))", "--"),
                                   (ax2, walked, "served: anchored at τ0, walked on the grid", "-")):
        ax.plot(*path0.T, color="0.4", lw=2.5, label="τ0 (validation, unseen start)")
        for t, d in zip(texts, paths):
            ax.plot(*d.T, lw=1.5, ls=style, label=f'"{t}"')
            ax.plot(*d[-1], "s", ms=4, color=ax.lines[-1].get_color())
        ax.plot(*path0[0], "ko")
        ax.set_xlim(-0.05, 1.05), ax.set_ylim(-0.05, 1.05), ax.set_aspect("equal")
        ax.set_xlabel("x (arena, 1 = 30 cells)"), ax.set_ylabel("y (arena)")
        ax.set_title(title, fontsize=9)
    ax2.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.02, 1.0))
    fig.suptitle("nav2d: one behaviour adjusted by four feedbacks", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def reacher_extrapolation(runs: dict[str, dict], path: Path) -> Path:
    """Fig. 6: final fingertip of D_tau(E_tau(tau_0) + lambda E_l("move right")) against lambda."""
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4.5))
    for name, ex in runs.items():
        fine = np.asarray(ex["final_fine"])
        line, = ax1.plot(ex["lambdas_fine"], fine[:, 0], lw=1, alpha=0.6)
        ax1.plot(ex["lambdas"], ex["final_x"], "o", color=line.get_color(),
                 label=f"{name} (λ=0..4 {'monotonic' if ex['monotonic'] else 'NOT monotonic'})")
        sc = ax2.scatter(fine[:, 0], fine[:, 1], c=ex["lambdas_fine"], cmap="viridis", s=14)
        ax2.plot(*ex["start_final"], "*", ms=12, color=line.get_color(), label=f"{name}: τ0's final fingertip")
    ax1.set_xlabel("λ"), ax1.set_ylabel("decoded final fingertip x (m)")
    ax1.axhline(0, color="0.8", lw=0.8)
    ax1.legend(fontsize=7)
    ax1.set_title("extrapolating \"move right\"", fontsize=9)
    circle = plt.Circle((0, 0), LINK0 + LINK1, fill=False, color="0.6", ls=":")
    ax2.add_patch(circle)
    ax2.plot(0, 0, "k+")
    ax2.set_aspect("equal"), ax2.set_xlim(-0.25, 0.25), ax2.set_ylim(-0.25, 0.25)
    ax2.set_title("decoded final fingertip on the plane (colour: λ; dotted: reach)", fontsize=9)
    fig.colorbar(sc, ax=ax2, label="λ")
    ax2.legend(fontsize=7)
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
    ax1.set_yscale("log"), ax1.set_xlabel("step"), ax1.set_ylabel("val_pred_mse (arena units)")
    ax2.set_xlabel("step"), ax2.set_ylabel("val_desc_ce (nats, sum over groups)")
    ax1.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
