"""The one config of a training run: data protocol, networks, losses, optimisation.

Every program in this package (one training, the ablation, the whole pipeline) builds its runs from
:class:`TrainConfig`; :mod:`training.presets` holds the named settings.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

from nudge.domains import DOMAINS

PROTOCOLS = ("paper", "grouped")
LOSS_TERMS = ("align", "pred", "tau", "desc")
"""The paper's four loss terms (§3.2)."""
EXTRA_TERMS = ("anchored", "final", "feasible")
"""Terms beyond the paper's (training.losses): ``anchored`` trains the anchored decoding the service returns,
``final`` the final position on the plane that feedback speaks of, ``feasible`` keeps the anchored decoding
within what the robot's motors can follow (reacher; training.feasibility)."""
SCHEDULES = ("constant", "cosine")


@dataclass(frozen=True)
class TrainConfig:
    # which domain's data to train on, one of nudge.domains.DOMAINS
    domain: str = "nav2d"
    # "paper": independent pairs, split by pair; "grouped": all labelled pairs within start groups, split by group
    protocol: str = "grouped"
    # trajectory budget (paper: 1000 pairs = 2000 trajectories)
    trajectories: int = 2000
    # nav2d "grouped": trajectories that share one start (reacher groups are a centre target + its 8 neighbours)
    group_size: int = 10
    # the behaviours in the data (reacher: controller families, nav2d: walk styles); () = the protocol's
    # default (training.data.pairs.default_behaviours); the leave-one-out evaluation drops one
    behaviours: tuple[str, ...] = ()
    # share of pairs ("paper") or start groups ("grouped") held out for validation (paper: 250 of 1000)
    val_fraction: float = 0.25
    # dimension of behaviour points and feedback vectors (paper: 32)
    embedding_dim: int = 32
    # units of the trajectory networks' wider hidden layer (the other has half); 0 = the paper's sizes
    hidden: int = 0
    # E_tau also reads the path on the plane the feedback speaks of (reacher: the fingertip, by forward
    # kinematics inside the graph), beside the raw state fields
    plane_features: bool = False
    # E_tau's point also holds a linear map of the standardised final plane point (needs plane_features):
    # a change of ending, what feedback speaks of, moves the point the same way whatever the path before it
    final_point: bool = False
    # D_tau's rate fields are the time derivatives of its decoded angles, not free outputs (training.model)
    derived_rates: bool = False
    # which loss terms are on (the ablation switches them off)
    losses: tuple[str, ...] = LOSS_TERMS
    # weight of L_pred + L_tau in the total loss
    lambda1: float = 1.0
    # weight of L_desc in the total loss
    lambda2: float = 1.0
    # weight of L_final in the total loss (when "final" is among the losses)
    lambda3: float = 1.0
    # weight of L_feasible in the total loss (when "feasible" is among the losses)
    lambda4: float = 1.0
    # Adam learning rate (paper: 1e-4)
    lr: float = 1e-4
    # "constant", or "cosine" decay to lr/20 over the run
    lr_schedule: str = "constant"
    # L2 penalty passed to Adam
    weight_decay: float = 0.0
    # passes over the training pairs
    epochs: int = 300
    # pairs per optimisation step
    batch_size: int = 32
    # share of each batch's pairs also given a new behaviour style (the same time warp, path detour and
    # start or end window on both trajectories, labelled again from where they end: training.augment) for a
    # second L_desc + L_align on the encoders and the feedback decoder (training.losses.style_loss; each
    # styled pair costs about a fifth of a step's pair); 0 = none. Reacher only (nav2d's walks are grid paths)
    augment: float = 0.0
    # validation evaluations over the run (the best checkpoint is chosen among them)
    evals: int = 60
    # seeds data generation, initialisation and batching
    seed: int = 0
    # torch intra-op threads for this run
    threads: int = 1
    # show tqdm progress bars
    progress: bool = True

    def __post_init__(self):
        if self.domain not in DOMAINS:
            raise ValueError(f"domain is {self.domain!r}; expected one of {sorted(DOMAINS)}")
        if self.protocol not in PROTOCOLS:
            raise ValueError(f"protocol is {self.protocol!r}; expected one of {PROTOCOLS}")
        if self.trajectories < 8:
            raise ValueError(f"trajectories is {self.trajectories}; expected at least 8")
        if self.group_size < 2:
            raise ValueError(f"group_size is {self.group_size}; expected at least 2 (a pair)")
        if not 0.0 < self.val_fraction < 1.0:
            raise ValueError(f"val_fraction is {self.val_fraction}; expected strictly between 0 and 1")
        if self.embedding_dim < 3:
            raise ValueError(f"embedding_dim is {self.embedding_dim}; expected at least 3 (the 3-D projection)")
        known = _known_behaviours(self.domain)
        if [b for b in self.behaviours if b not in known]:
            raise ValueError(f"behaviours is {self.behaviours!r}; expected a subset of {known} for {self.domain}")
        unknown = [t for t in self.losses if t not in LOSS_TERMS + EXTRA_TERMS]
        if unknown or not self.losses:
            raise ValueError(f"losses is {self.losses!r}; expected a non-empty subset of {LOSS_TERMS + EXTRA_TERMS}")
        if self.hidden < 0:
            raise ValueError(f"hidden is {self.hidden}; expected >= 0 (0 = the paper's sizes)")
        for name in ("lambda1", "lambda2", "lambda3", "lambda4", "weight_decay"):
            if getattr(self, name) < 0:
                raise ValueError(f"{name} is {getattr(self, name)}; expected >= 0")
        if self.final_point and not self.plane_features:
            raise ValueError("final_point is True with plane_features False; the final plane point is read "
                             "from the plane path (set plane_features)")
        if not 0.0 <= self.augment <= 1.0:
            raise ValueError(f"augment is {self.augment}; expected a share in [0, 1]")
        if self.augment and self.domain != "reacher":
            raise ValueError(f"augment is {self.augment} for {self.domain}; only the reacher's trajectories take "
                             "time warps and detours (set 0)")
        if not 0.0 < self.lr < 1.0:
            raise ValueError(f"lr is {self.lr}; expected in (0, 1)")
        if self.lr_schedule not in SCHEDULES:
            raise ValueError(f"lr_schedule is {self.lr_schedule!r}; expected one of {SCHEDULES}")
        for name in ("epochs", "batch_size", "evals", "threads"):
            if getattr(self, name) < 1:
                raise ValueError(f"{name} is {getattr(self, name)}; expected >= 1")

    def to_json(self) -> dict:
        d = asdict(self)
        d["losses"] = list(self.losses)
        d["behaviours"] = list(self.behaviours)
        return d


def _known_behaviours(domain: str) -> tuple[str, ...]:
    from training.data.pairs import generators
    return tuple(generators()[domain].KNOWN)
