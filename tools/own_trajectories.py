"""Your own trajectories, end to end: a Gymnasium Reacher-v5 episode recorded at 100 Hz by a controller of
the caller's own, converted, adjusted "reach higher" with verification, the answer's actions replayed in a
fresh Reacher-v5, and two such episodes described. Writes ``docs/own_trajectories.md`` with its output.

    python -m tools.own_trajectories --docs docs                   # starts a server on artifacts/
    python -m tools.own_trajectories --target 127.0.0.1:50051      # a running server; prints only

Needs the ``train`` extra's gymnasium (MuJoCo) on this side: the caller's robot.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path

if __package__ in (None, ""):  # run as a script: make the repository importable
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import numpy as np

from nudge.domains.reacher.spec import LINK0, LINK1, fingertip


@dataclass(frozen=True)
class ExampleConfig:
    """What the example records and where it asks."""

    # the server to call; "" starts one on `artifacts`
    target: str = ""
    # trained models for the server this program starts
    artifacts: str = "artifacts"
    # write own_trajectories.md into this directory; "" prints only
    docs: str = ""
    # Reacher-v5's seed for the episode's start and target
    seed: int = 4
    # MuJoCo steps per control step: 1 records at 100 Hz (dt 0.01 s), Reacher-v5's default 2 at 50 Hz
    frame_skip: int = 1
    # the PD gains of the caller's own controller, per rad and per rad/s of joint error (Reacher-v5 actions)
    kp: float = 3.0
    kd: float = 0.25

    def validate(self) -> "ExampleConfig":
        problems = []
        if self.frame_skip not in (1, 2):
            problems.append(f"frame_skip is {self.frame_skip}; expected 1 (100 Hz) or 2 (Reacher-v5's 50 Hz)")
        if not (self.kp > 0 and self.kd >= 0):
            problems.append(f"kp {self.kp}, kd {self.kd}; expected kp > 0 and kd >= 0")
        if not self.target and not Path(self.artifacts).is_dir():
            problems.append(f"artifacts {self.artifacts!r} is not a directory (train first, or pass --target)")
        if problems:
            raise ValueError("; ".join(problems))
        return self


def joint_goal(target: np.ndarray) -> np.ndarray:
    """The caller's own inverse kinematics: elbow-up angles that put the fingertip at ``target``."""
    r = float(np.clip(np.hypot(*target), abs(LINK0 - LINK1) + 1e-6, LINK0 + LINK1 - 1e-6))
    elbow = np.arccos(np.clip((r * r - LINK0 ** 2 - LINK1 ** 2) / (2 * LINK0 * LINK1), -1, 1))
    shoulder = np.arctan2(target[1], target[0]) - np.arctan2(LINK1 * np.sin(elbow), LINK0 + LINK1 * np.cos(elbow))
    return np.array([shoulder, elbow])


def record(cfg: ExampleConfig, target_shift=(0.0, 0.0)):
    """One Reacher-v5 episode of 1 s under a PD controller to the env's target (moved by ``target_shift``
    metres): its observations (steps + 1, 10), and the env's qpos/qvel at the start."""
    import gymnasium as gym

    steps = int(round(1.0 / (0.01 * cfg.frame_skip)))
    env = gym.make("Reacher-v5", frame_skip=cfg.frame_skip, max_episode_steps=steps)
    obs, _ = env.reset(seed=cfg.seed)
    data = env.unwrapped.data
    start = (data.qpos.copy(), data.qvel.copy())
    goal = joint_goal(obs[4:6] + np.asarray(target_shift))
    observations = [obs]
    for _ in range(steps):
        q, v = data.qpos[:2], data.qvel[:2]
        error = (goal - q + np.pi) % (2 * np.pi) - np.pi
        obs, *_ = env.step(np.clip(cfg.kp * error - cfg.kd * v, -1, 1).astype(np.float32))
        observations.append(obs)
    env.close()
    return np.array(observations), start, 0.01 * cfg.frame_skip


def replay(start, actions: np.ndarray) -> np.ndarray:
    """The answer's actions (Reacher-v5 units, one per 0.02 s) in a fresh Reacher-v5 set to the episode's
    start: the fingertip where they end (m)."""
    import gymnasium as gym

    env = gym.make("Reacher-v5")
    env.reset(seed=0)
    env.unwrapped.set_state(*start)
    for a in actions:
        env.step(np.asarray(a, np.float32))
    tip = env.unwrapped.get_body_com("fingertip")[:2].copy()
    env.close()
    return tip


def run(cfg: ExampleConfig, target: str) -> list[str]:
    """The example against the server at ``target``; returns the lines it prints."""
    from clients.client import NudgeClient
    from nudge.domains.reacher import from_gymnasium, target_of

    out = []
    say = out.append
    observations, start, dt = record(cfg)
    say(f"recorded a Reacher-v5 episode: {observations.shape[0]} observations x {observations.shape[1]} at dt {dt:g} s "
        f"(frame_skip {cfg.frame_skip}), target {np.round(target_of(observations) * 100, 1).tolist()} cm")
    states = from_gymnasium(observations, dt=dt)
    say(f"from_gymnasium -> states {list(states.shape)}: theta1 {states[0, 0]:+.3f} .. {states[-1, 0]:+.3f} rad, "
        f"theta2 {states[0, 1]:+.3f} .. {states[-1, 1]:+.3f} rad")
    with NudgeClient(target, timeout=60) as c:
        r = c.adjust(states, "reach higher", verify=True, dt=dt)
        say(f"adjust 'reach higher' (dt={dt:g}): input: {r.input_report.note}")
        say(f"  answer: {list(r.trajectory.shape)} states in the model's layout; familiarity: "
            f"{'familiar' if r.familiarity.familiar else 'UNFAMILIAR'}")
        v = r.verification
        say(f"  verification: {'PASSED' if v.passed else 'FAILED'}: {v.summary}")
        tip = replay(start, v.actions)
        said = np.asarray(v.realized_final)
        say(f"  its {len(v.actions)} actions replayed in a fresh Reacher-v5 from the episode's start: fingertip at "
            f"{np.round(tip * 100, 2).tolist()} cm ({np.linalg.norm(tip - said) * 1000:.2f} mm from the answer's "
            f"realized_final); the episode ended at "
            f"{np.round(fingertip(states[-1, 0], states[-1, 1]) * 100, 2).tolist()} cm")
        higher, *_ = record(cfg, target_shift=(0.0, 0.05))
        d = c.describe(states, from_gymnasium(higher, dt=dt), dt=dt)
        say(f"describe two own episodes (the second's target 5 cm higher, both dt={dt:g}): {d.text!r}, confidence "
            f"{d.confidence:.2f}; measured: {d.sized_text}")
    return out


PAGE = """# Your own trajectories

The service's models read trajectories in one layout (`cli.py info` prints it): the reacher's 51 states of
(theta1, theta2, theta1_dot, theta2_dot) 0.02 s apart, nav2d's 61 positions in arena units. Your own data
need not be in it:

- **Gymnasium Reacher-v5 observations** convert with `nudge.domains.reacher.from_gymnasium(observations,
  dt)`: the angles are read back from their cosines and sines and unwrapped (continuous through ±π, each
  step's 2π-copy the one the joint rates predict), the rates taken as they are, and the fingertip columns
  checked against the angles, so another layout is refused rather than misread. The docstring holds the
  column table; `from_qpos_qvel(qpos, qvel)` and `state_of(env.unwrapped.data)` read MuJoCo's state
  directly.
- **Any length and rate**: send `dt=` (Python client), `--dt` (CLI) or `input_layout.dt` (gRPC). The
  server resamples to the model's 51 states at 0.02 s (`nudge/resampling.py`): a cubic Hermite spline in
  time on each angle with its rate as the slope, the rate the spline's derivative, so rates stay
  consistent with angles (a ramp stays the ramp). A shorter trajectory is held at its end only when it has
  come to rest there, a longer one cut at 1 s only when its fingertip moves under 2 mm after it; states
  more than 0.05 s apart, under 2 states, a stated dt that the trajectory's own rates contradict (they
  imply another one), a non-finite value: each is refused with INVALID_ARGUMENT saying why, since
  resampling would change the behaviour.
- **Whole turns**: a shoulder angle several turns on (a robot that has been running) is shifted by whole
  turns to start near 0, which changes nothing on a planar arm. A shoulder that goes **the long way
  round**, past ±3.4 rad from a start near 0, is refused naming the range (`SHOULDER_LIMIT` in
  `nudge/domains/reacher/spec.py`): the models hold such motion only by accident and answered it badly. The
  elbow is a limited joint and is never shifted round.
- **nav2d in cells**: `unit="cells"` (`--units cells`) instead of arena units (cells ÷ 30); Info lists each
  field's `input_units`. A walk of fewer than 60 moves is held where its agent stopped; one of more is cut
  only after its last move; nav2d's states are moves, so no other dt is read.

Answers are always in the **model's layout** (its length, dt and units): they are what the robot's model
executes and verification judges. Each answer's `input_report` (the CLI's `input` line) says what was done
to the request's trajectories; a client that wants its own rate back resamples the answer with
`nudge.resampling.hermite`. A batch takes one layout for all its items (each prepared on its own, one
report); Describe's `before` and `after` share the request's layout and may differ in length. A
conversation's turns are the model's layout: `client.session(trajectory, dt=...)` converts the start on the
client (`nudge.inputs.prepare`, the server's own code), and the server refuses `input_layout` with a
`conversation`. Old callers, who send the model's layout without `input_layout`, are answered exactly as
before.

## One Gymnasium Reacher-v5 episode, end to end

`python -m tools.own_trajectories --docs docs` (it starts a server on `artifacts/`; `--target HOST:PORT`
uses a running one) records an episode with Gymnasium at 100 Hz (`frame_skip=1`: 101 observations over
1 s) under a PD controller of its own to the env's target, converts it with `from_gymnasium`, asks the
service to make it "reach higher" with verification, replays the answer's actions in a fresh Reacher-v5
from the episode's start, and describes two such episodes (the second to a target 5 cm higher). Its output:

```text
{output}
```

In Python:

```python
import gymnasium as gym
from clients import NudgeClient
from nudge.domains.reacher import from_gymnasium

env = gym.make("Reacher-v5", frame_skip=1, max_episode_steps=100)   # 100 Hz
obs, _ = env.reset(seed=4)
observations = [obs]
for _ in range(100):
    obs, *_ = env.step(my_controller(obs))    # yours; the program above uses a joint-space PD
    observations.append(obs)
states = from_gymnasium(observations, dt=0.01)                      # (101, 4), angles unwrapped
with NudgeClient("127.0.0.1:50051") as c:
    r = c.adjust(states, "reach higher", verify=True, dt=0.01)
    r.input_report.note      # "resampled from 101 states at 0.01 s (1 s) to the model's 51 states at 0.02 s ..."
    r.verification.actions   # (50, 2) Reacher-v5 actions, one per 0.02 s, from the episode's start
```

From the command line, `.venv/bin/python clients/cli.py adjust --trajectory episode.npy --gymnasium --dt 0.01
--feedback "reach higher"` reads a `.npy` of observations; `--units cells` sends nav2d positions in cells.
"""


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    d = ExampleConfig()
    ap.add_argument("--target", default=d.target, help="a running server (default: start one on --artifacts)")
    ap.add_argument("--artifacts", default=d.artifacts, help=f"models for the started server (default {d.artifacts})")
    ap.add_argument("--docs", default=d.docs, help="write own_trajectories.md into this directory")
    ap.add_argument("--seed", type=int, default=d.seed, help=f"Reacher-v5's seed (default {d.seed})")
    ap.add_argument("--frame-skip", type=int, default=d.frame_skip, help="1: 100 Hz (default), 2: 50 Hz")
    args = ap.parse_args(argv)
    try:
        cfg = ExampleConfig(args.target, args.artifacts, args.docs, args.seed, args.frame_skip).validate()
    except ValueError as e:
        ap.error(str(e))
    if cfg.target:
        lines = run(cfg, cfg.target)
    else:
        from tools.server_process import ServerProcess

        with tempfile.TemporaryDirectory() as tmp, ServerProcess(artifacts=cfg.artifacts, recordings=tmp) as server:
            lines = run(cfg, server.target)
    print("\n".join(lines))
    if cfg.docs:
        path = Path(cfg.docs) / "own_trajectories.md"
        path.write_text(PAGE.replace("{output}", "\n".join(lines)))
        print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
