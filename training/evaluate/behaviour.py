"""How a trained model does on one behaviour's pairs: Describe, verified Adjust and "stay", as served.

For each pair (tau_1, tau_2, f) of a behaviour (typically one the model never saw):

- **Describe** is right when D_l(E_tau(tau_2) - E_tau(tau_1)) names f in every word group. It is also
  scored on the *clear* pairs alone: those whose label a move 20% shorter or longer would not change (a
  change near a bin's edge is one people would describe either way).
- **Adjust** executes the adjusted tau_1 the way the service's verification does
  (:meth:`nudge.domains.base.Domain.execute`: the reacher tracked over MuJoCo's identified dynamics, MuJoCo
  stepping near the elbow's limit; nav2d a grid walk) and judges the
  realized change of the final position against f with the service's rule (:func:`nudge.judging.judge`)
  and its tracking bound. Both decodings are scored: ``anchored`` (what the service
  returns, :func:`nudge.anchoring.anchor`) and ``plain`` (the paper's D_tau(E_tau(tau_1) + E_l(f))). The
  anchored Adjust is also scored as a verified call answers it (``adjust_pass_corrected``): a first
  decoding that fails is corrected in execution by the service's loop (:mod:`training.evaluate.correction`).
- **stay** runs Adjust with the "stay" label on each tau_1: the final-position error it leaves (metres on
  the reacher), and the same for the bare reconstruction D_tau(E_tau(tau_1)).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np
import torch

from nudge.anchoring import anchor
from nudge.domains import get_domain
from nudge.judging import judge
from training.data.pairs import Pairs
from training.evaluate.correction import Networks, corrected_pass
from training.model import JointModel


@dataclass(frozen=True)
class Scores:
    # pairs scored
    pairs: int
    # share of pairs Describe names right (every word group)
    describe_accuracy: float
    # share of pairs whose described word is within one bin of the right one in every group (nav2d: cells)
    describe_within_one: float
    # share of Adjusts (f other than "stay") whose execution passes the service's check
    adjust_pass: float
    # median angle (degrees) between the realized change and the direction f asks for
    median_angle_deg: float
    # median |realized change| / the step the feedback names (1 = exactly the asked size)
    median_change_ratio: float
    # median final-position error (plane units) of Adjust "stay"
    stay_median_error: float
    # median final-position error (plane units) of the bare reconstruction D_tau(E_tau(tau_1))
    reconstruction_median_error: float
    # largest distance (plane units) of the returned trajectory's first position from tau_1's
    max_start_error: float
    # Describe's accuracy on the pairs whose label a 20% shorter or longer change would keep
    describe_accuracy_clear: float = float("nan")
    # share of Adjusts that pass as a verified call answers them: the first decoding, or where it fails its
    # correction in execution (anchored only; NaN for plain, and in results written before it)
    adjust_pass_corrected: float = float("nan")
    # share of such clear pairs
    clear_share: float = float("nan")
    # share of Adjusts whose first decoding the tracker did not follow within the domain's bound (the
    # verification fails those whatever their final position; NaN in results written before it)
    tracking_failures: float = float("nan")

    def to_json(self) -> dict:
        return asdict(self)


@torch.no_grad()
def _decode(model: JointModel, tau: np.ndarray, words: np.ndarray):
    """-> D_tau(E_tau(tau)), D_tau(E_tau(tau) + E_l(f)), E_tau(tau); all numpy."""
    t = torch.from_numpy(np.ascontiguousarray(tau, np.float32))
    z = model.trajectory_encoder(t)  # (n, dim)
    v = model.feedback_encoder(torch.from_numpy(words))  # (n, dim)
    return model.trajectory_decoder(z).numpy(), model.trajectory_decoder(z + v).numpy(), z


@torch.no_grad()
def score(model: JointModel, domain_name: str, pairs: Pairs, *, limit: int = 600, seed: int = 0
          ) -> dict[str, Scores]:
    """Scores of the ``anchored`` and ``plain`` decodings on up to ``limit`` pairs of ``pairs``."""
    domain = get_domain(domain_name)
    rng = np.random.default_rng(seed)
    idx = np.sort(rng.choice(len(pairs), size=min(limit, len(pairs)), replace=False))
    p = pairs.subset(idx)
    tau1, tau2 = p.trajectories[p.first], p.trajectories[p.second]  # (n, T, S) each
    vocab = domain.vocab
    # Describe
    z1 = model.trajectory_encoder(torch.from_numpy(tau1))
    z2 = model.trajectory_encoder(torch.from_numpy(tau2))
    probs = model.feedback_decoder(z2 - z1).numpy()
    named = vocab.argmax(probs)  # (n, groups)
    described = (named == p.labels).all(axis=1)
    within_one = (np.abs(named - p.labels) <= 1).all(axis=1)
    clear = clear_pairs(domain, p)
    # Adjust with each pair's own feedback, and with "stay"
    stay = domain.label_of_displacement(np.zeros(2))
    networks = Networks(model, domain)
    recon, adjusted, z = _decode(model, tau1, vocab.bag_of_words(p.labels))
    _, stayed, _ = _decode(model, tau1, vocab.bag_of_words([stay] * len(p)))
    out = {}
    for mode in ("anchored", "plain"):
        if mode == "anchored":
            returned, kept = anchor(domain.layout, tau1, recon, adjusted), anchor(domain.layout, tau1, recon, stayed)
        else:
            returned, kept = adjusted, stayed
        passed, corrected, untracked, angles, ratios, stay_err = [], [], [], [], [], []
        for k in range(len(p)):
            label = tuple(int(x) for x in p.labels[k])
            original_final = domain.reference_final(tau1[k])
            if label != stay:
                ex = domain.execute(returned[k])
                j = judge(domain, ex.final - original_final, label, 1.0)
                untracked.append(not domain.tracked(ex))
                passed.append(j.ok and not untracked[-1])
                if mode == "anchored":
                    corrected.append(passed[-1] or corrected_pass(networks, tau1[k], z[k].numpy(), label))
                angles.append(j.angle_deg)
                asked = np.linalg.norm(domain.direction_of(label))
                ratios.append(float(np.linalg.norm(ex.final - original_final) / asked))
            ex = domain.execute(kept[k])
            stay_err.append(float(np.linalg.norm(ex.final - original_final)))
        start_err = np.linalg.norm(domain.plane_path(returned[:, 0]) - domain.plane_path(tau1[:, 0]), axis=-1)
        out[mode] = Scores(
            pairs=len(p), describe_accuracy=float(described.mean()), describe_within_one=float(within_one.mean()),
            adjust_pass=float(np.mean(passed)) if passed else float("nan"),
            median_angle_deg=float(np.median(angles)) if angles else float("nan"),
            median_change_ratio=float(np.median(ratios)) if ratios else float("nan"),
            stay_median_error=float(np.median(stay_err)),
            reconstruction_median_error=float(np.median(np.linalg.norm(
                domain.final_position(recon) - domain.final_position(tau1), axis=-1))),
            max_start_error=float(start_err.max()),
            describe_accuracy_clear=float(described[clear].mean()) if clear.any() else float("nan"),
            clear_share=float(clear.mean()),
            adjust_pass_corrected=float(np.mean(corrected)) if corrected else float("nan"),
            tracking_failures=float(np.mean(untracked)) if untracked else float("nan"))
    return out


def clear_pairs(domain, pairs: Pairs) -> np.ndarray:
    """(n,) bool: the pair's label is the same for its realized change scaled by 0.8 and by 1.2."""
    final = domain.final_position(pairs.trajectories)
    change = final[pairs.second] - final[pairs.first]  # (n, 2)
    return np.array([domain.label_of_displacement(0.8 * c) == tuple(lab) == domain.label_of_displacement(1.2 * c)
                     for c, lab in zip(change, pairs.labels.tolist())])
