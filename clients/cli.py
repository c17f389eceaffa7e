"""Command line client of the nudge service.

    python clients/cli.py adjust --feedback "reach higher"     # built-in example, verified, recorded
    python clients/cli.py info | health
    python clients/cli.py encode --feedback "move right"       # or --trajectory FILE
    python clients/cli.py describe --before a.npy --after b.npy
    python clients/cli.py extrapolate --feedback "move right" --lambdas 0,1,2   # or --range 0 2 5
    python clients/cli.py adjust --feedback "reach higher" --save adjust.rrd  # the recording, copied here
    python clients/cli.py adjust --feedback "reach higher" --connect   # ... shown live in a running `rerun`
    python clients/cli.py adjust --dx -2 --dy 1        # a sized ask: 2 cm left and 1 cm up, met in execution
    python clients/cli.py adjust --dx 0 --dy 1 --unsized --steps 0.5   # half a step up, direction only
    python clients/cli.py adjust --session s.json --feedback "move 3 cm left"   # a conversation's turns:
    python clients/cli.py adjust --session s.json --feedback "a bit more"       # read against the earlier ones
    python clients/cli.py session show --session s.json      # or: session reset --session s.json

Common options (before or after the subcommand): --target HOST:PORT (default $NUDGE_TARGET, else
127.0.0.1:50051; dns:///HOST:PORT spreads calls over every address), --domain
(reacher | nav2d, default reacher), --json (machine-readable JSON on stdout), --timeout, --retries.
Trajectories come from --trajectory FILE (.npy, or .json holding a list of states or {"trajectory": [...]});
without one, the domain's built-in example (clients/examples/) is used. Your own trajectories may hold any
number of states with --dt SECONDS (between states) and/or --units UNIT (nav2d: cells): the server resamples
them to the model's layout or refuses saying why, and the answer's "input" line says what it did;
--gymnasium reads the files as Gymnasium Reacher-v5 observations (steps x 10). ``--batch FILE.npy`` (encode,
adjust, extrapolate) sends a (batch, length, state_dim) array as one call and prints one result per item. adjust, describe and extrapolate
verify and record by default (--no-verify, --no-record). adjust and extrapolate take --feedback TEXT, or a
structured ask instead: --dx/--dy, a change of the final position in the domain's display unit (`info`
shows it: reacher cm, nav2d whole cells), realized to tolerance; --unsized sends only its direction, at
--steps feedback steps.

Security: --tls-ca FILE (PEM roots: TLS), --tls-cert/--tls-key (client certificate: mutual TLS),
--token-file FILE or env NUDGE_TOKEN (bearer token).

Exit status: 0 on success, 1 when the server refuses or cannot be reached (one line on stderr), or with
--strict when a verification failed or a sized ask was not met; 2 for a bad command line or trajectory
file. --strict also has the server refuse feedback text it did not read exactly (short of a sure reading
by its sentence encoder). Output cut short by a closed pipe (``| head``) ends quietly.
"""

from __future__ import annotations

import sys
from pathlib import Path

if __package__ in (None, ""):  # run as a script: find the repository, and its .venv if this python lacks deps
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
    from clients.bootstrap import prepare
    prepare(__file__)

import argparse
import json
import os
from dataclasses import dataclass, fields

import numpy as np

from clients import summary
from clients.client import DEFAULT_TARGET, NudgeClient, NudgeClientError
from clients.examples import TrajectoryFileError, example_trajectory, load_trajectory
from clients.live import DEFAULT_VIEWER, ViewerError
from clients.results import Ask, as_json
from clients.session import Session
from nudge.domains import DOMAINS


@dataclass(frozen=True)
class CliConfig:
    """The options every subcommand shares."""

    # server address: host:port, dns:///host:port (every address, round-robin) or ipv4:a:p,b:p; env NUDGE_TARGET
    target: str = os.environ.get("NUDGE_TARGET") or DEFAULT_TARGET
    # the domain requests name (reacher or nav2d); also picks the built-in example trajectory
    domain: str = "reacher"
    # print machine-readable JSON on stdout instead of the readable summary
    json: bool = False
    # seconds each call may take (its gRPC deadline)
    timeout: float = 10.0
    # extra attempts while the server is UNAVAILABLE, with exponential backoff
    retries: int = 3
    # PEM root certificates: connect with TLS; None = plaintext
    tls_ca: str | None = None
    # PEM client certificate and key, for servers that require mutual TLS
    tls_cert: str | None = None
    tls_key: str | None = None
    # file holding the bearer token (else env NUDGE_TOKEN)
    token_file: str | None = None
    # adjust, extrapolate: the server refuses text not read exactly (its grammar's or rules' own words) short
    # of a sure encoder reading, and the CLI exits 1 when a verification failed or a sized ask was not met
    strict: bool = False

    def validate(self) -> "CliConfig":
        problems = []
        if ":" not in self.target:
            problems.append(f"--target is {self.target!r}; expected host:port such as {DEFAULT_TARGET}")
        if not self.timeout > 0:
            problems.append(f"--timeout is {self.timeout:g}; expected seconds > 0")
        if self.retries < 0:
            problems.append(f"--retries is {self.retries}; expected 0 or more")
        if (self.tls_cert is None) != (self.tls_key is None):
            problems.append("--tls-cert and --tls-key go together")
        for name in ("tls_ca", "tls_cert", "tls_key", "token_file"):
            value = getattr(self, name)
            if value is not None and not Path(value).is_file():
                problems.append(f"--{name.replace('_', '-')} {value!r} is not a readable file")
        if problems:
            raise ValueError("; ".join(problems))
        return self


@dataclass(frozen=True)
class Output:
    # what --json prints
    data: object
    # what a person reads
    text: str
    # False: exit 1 after printing (health not SERVING)
    ok: bool = True


def _trajectory(args, flag: str = "trajectory", which: str = "before") -> np.ndarray:
    path = getattr(args, flag, None)
    if not path:
        return example_trajectory(args.domain, which)
    x = load_trajectory(path)
    if getattr(args, "gymnasium", False):
        from nudge.domains.reacher import from_gymnasium
        from nudge.errors import InvalidInput

        try:
            return from_gymnasium(x, dt=args.dt or 0.02)
        except InvalidInput as e:
            raise TrajectoryFileError(f"--gymnasium {path}: {e}") from None
    return x


def _own(args) -> dict:
    """The calls' dt= and unit= when the command line states the trajectories' own layout (--dt, --units)."""
    dt, unit = getattr(args, "dt", None), getattr(args, "units", None)
    if getattr(args, "gymnasium", False) and args.domain != "reacher":
        raise argparse.ArgumentTypeError("--gymnasium reads Reacher-v5 observations: it goes with --domain reacher")
    if getattr(args, "gymnasium", False) and dt is None:
        dt = 0.0  # the observations' own length goes to the server, which resamples it if need be
    return {} if dt is None and unit is None else {"dt": dt, "unit": unit}


def _as_model(args, x: np.ndarray) -> np.ndarray:
    """``x`` in the model's layout (what the answers are in), for comparing with them; as the server does it."""
    own = _own(args)
    if not own or x.ndim != 2:
        return x
    from nudge.domains import get_domain
    from nudge.inputs import InputLayout, prepare

    return prepare(get_domain(args.domain), x, InputLayout(own["dt"] or 0.0, own["unit"] or "")).trajectory


def _lambdas(text: str) -> list[float]:
    try:
        return [float(v) for v in text.split(",") if v.strip()]
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected comma-separated numbers like 0,1,2; got {text!r}") from None


def _save_recording(c: NudgeClient, args, out: Output) -> Output:
    """With --save: the call's recording, fetched from the server (FetchRecording) into the named file.
    With --connect: fetched the same way and streamed to a running Rerun viewer (clients.live)."""
    save, connect = getattr(args, "save", None), getattr(args, "connect", None)
    if not save and connect is None:
        return out
    name = out.data.get("recording") if isinstance(out.data, dict) else None
    if not name:
        raise argparse.ArgumentTypeError("--save and --connect need a recording; drop --no-record")
    data, text = dict(out.data), out.text
    if save:
        size = c.fetch_recording(name, save)
        data["saved_recording"] = save
        text += f"\nsaved the recording to {save} ({size} bytes): open it with `.venv/bin/rerun {save}`"
    if connect is not None:
        streamed = c.stream_recording(name, connect or None)
        data["streamed_to"] = streamed.url
        text += f"\nstreamed the recording to the Rerun viewer at {streamed.url}"
    return Output(data, text, out.ok)


def _save(path: str | None, trajectory: np.ndarray) -> None:
    if not path:
        return
    if path.endswith(".json"):
        Path(path).write_text(json.dumps({"trajectory": trajectory.tolist()}) + "\n")
    else:
        np.save(path, trajectory)


# ---- subcommands: (client, args) -> Output -------------------------------------------------------------

def cmd_info(c: NudgeClient, args) -> Output:
    info = c.info()
    return Output(as_json(info), summary.info_text(info))


def cmd_health(c: NudgeClient, args) -> Output:
    status = c.health(args.service)
    return Output({"status": status}, status, ok=status == "SERVING")


def _batch(path: str) -> np.ndarray:
    try:
        a = np.load(path, allow_pickle=False)
    except (OSError, ValueError) as e:
        raise TrajectoryFileError(f"cannot read --batch {path}: {e}") from None
    if a.ndim != 3:
        raise TrajectoryFileError(f"--batch {path} holds shape {list(a.shape)}; expected [batch, length, state_dim]")
    return a.astype(np.float32)


def _items(results, text) -> Output:
    return Output([as_json(r) for r in results],
                  "\n\n".join(f"[{i}]\n{text(r)}" for i, r in enumerate(results)))


def cmd_encode(c: NudgeClient, args) -> Output:
    if getattr(args, "batch", None):
        return _items(c.encode_trajectories(_batch(args.batch), domain=args.domain, **_own(args)), summary.encode_text)
    if args.feedback is not None:
        r = c.encode_feedback(args.feedback, domain=args.domain)
    else:
        r = c.encode_trajectory(_trajectory(args), domain=args.domain, **_own(args))
    return Output(as_json(r), summary.encode_text(r))


def _feedback_or_ask(args) -> dict:
    """The call's feedback: {"feedback": TEXT}, or {"ask": Ask} from --dx/--dy (--unsized, --steps)."""
    asked = args.dx is not None or args.dy is not None
    if asked and args.feedback is not None:
        raise argparse.ArgumentTypeError("--feedback or --dx/--dy, not both: the ask is sent instead of text")
    if not asked:
        if args.unsized or args.steps is not None:
            raise argparse.ArgumentTypeError("--unsized and --steps shape an ask: give --dx/--dy with them")
        if args.feedback is None:
            raise argparse.ArgumentTypeError(f"{args.command} needs --feedback TEXT, or --dx/--dy (a change in the "
                                             f"domain's display unit: {_display_units()})")
        return {"feedback": args.feedback}
    if args.steps is not None and not args.unsized:
        raise argparse.ArgumentTypeError("--steps sizes an --unsized ask; a sized ask's --dx/--dy are its size")
    dx, dy = args.dx or 0.0, args.dy or 0.0
    return {"ask": Ask.direction(dx, dy, args.steps if args.steps is not None else 1.0) if args.unsized
            else Ask.change(dx, dy)}


def _display_units() -> str:
    return ", ".join(f"{d.name} {d.display_unit}" for d in DOMAINS.values())


def _one_trajectory_only(args) -> None:
    if args.session:
        raise argparse.ArgumentTypeError("--batch and --session do not go together: a session's turns are one "
                                         "trajectory's")
    if args.dx is not None or args.dy is not None or args.strict:
        raise argparse.ArgumentTypeError("--batch takes --feedback only: --dx/--dy and --strict are for one "
                                         "trajectory")


def cmd_adjust(c: NudgeClient, args) -> Output:
    if args.batch:
        _one_trajectory_only(args)
        if args.feedback is None:
            raise argparse.ArgumentTypeError("--batch needs --feedback TEXT")
        originals = _batch(args.batch)
        rs = c.adjust_batch(originals, args.feedback, domain=args.domain, verify=args.verify, record=args.record,
                            decoding=args.decoding, **_own(args))
        originals = np.stack([_as_model(args, o) for o in originals])
        _save(args.out, np.stack([r.trajectory for r in rs]))
        return Output([as_json(r) for r in rs], "\n\n".join(
            f"[{i}]\n{summary.adjust_text(r, o)}" for i, (r, o) in enumerate(zip(rs, originals))))
    what = _feedback_or_ask(args)
    if args.session:
        return _adjust_turn(c, args, what)
    original = _trajectory(args)
    r = c.adjust(original, domain=args.domain, verify=args.verify, record=args.record, decoding=args.decoding,
                 strict=args.strict, open_loop=args.open_loop, **what, **_own(args))
    original = _as_model(args, original)
    _save(args.out, r.trajectory)
    failed = (r.verification is not None and not r.verification.passed) or \
        (r.realization is not None and not r.realization.met)
    return _save_recording(c, args, Output(as_json(r), summary.adjust_text(r, original),
                                           ok=not (args.strict and failed)))


def _session(c: NudgeClient, args, create: bool) -> Session:
    """The session in ``--session FILE``: loaded when the file exists (its domain stands), else a new one
    from --trajectory (or the built-in example) when ``create``."""
    path = Path(args.session)
    if path.exists():
        try:
            s = Session.load(c, path)
        except ValueError as e:
            raise argparse.ArgumentTypeError(str(e)) from None
        if getattr(args, "trajectory", None):
            raise argparse.ArgumentTypeError(f"--trajectory starts a session, and {path} holds one already: its "
                                             "turns go on from their last behaviour (`session reset` to start over)")
        if args.domain_given and args.domain != s.domain:
            raise argparse.ArgumentTypeError(f"{path} is a {s.domain} session; --domain {args.domain} does not fit it")
        return s
    if not create:
        raise argparse.ArgumentTypeError(f"no session file {path}: `adjust --session {path} --feedback ...` starts one")
    own = _own(args)
    return c.session(_trajectory(args), domain=args.domain, verify=args.verify, **own)


def _adjust_turn(c: NudgeClient, args, what: dict) -> Output:
    """One turn of the conversation in --session FILE, which moves on (the file is rewritten) when the server
    answers."""
    if args.decoding != "anchored":
        raise argparse.ArgumentTypeError("a session's turns are decoded anchored; drop --decoding plain")
    s = _session(c, args, create=True)
    before = s.trajectory
    r = s.adjust(verify=args.verify, record=args.record, strict=args.strict, **what)
    s.save(args.session)
    _save(args.out, s.trajectory)
    failed = (r.verification is not None and not r.verification.passed) or \
        (r.realization is not None and not r.realization.met)
    text = summary.adjust_text(r, before) + "\n" + summary.turn_text(r.turn, len(s.history), s.domain)
    return _save_recording(c, args, Output({**as_json(r), "session": args.session}, text,
                                           ok=not (args.strict and failed)))


def cmd_session(c: NudgeClient, args) -> Output:
    if not args.session:
        raise argparse.ArgumentTypeError("session needs --session FILE")
    s = _session(c, args, create=False)
    if args.action == "reset":
        s.reset()
        s.save(args.session)
        return Output({"session": args.session, "turns": 0},
                      f"{args.session}: turns cleared; the next turn starts from the session's start")
    history = s.history
    return Output({"session": args.session, "domain": s.domain, "turns": [as_json(t) for t in history]},
                  summary.session_text(history, s.domain))


def cmd_describe(c: NudgeClient, args) -> Output:
    before, after = _trajectory(args, "before", "before"), _trajectory(args, "after", "after")
    r = c.describe(before, after, domain=args.domain, record=args.record, **_own(args))
    return _save_recording(c, args, Output(as_json(r), summary.describe_text(r)))


def cmd_extrapolate(c: NudgeClient, args) -> Output:
    what = _feedback_or_ask(args)
    original = _trajectory(args)
    if args.range is not None:
        start, stop, count = args.range
        if count != int(count):
            raise argparse.ArgumentTypeError(f"--range COUNT must be a whole number, got {count:g}")
        kw = {"range": (start, stop, int(count))}
    else:
        kw = {"lambdas": args.lambdas}
    r = c.extrapolate(original, domain=args.domain, verify=args.verify, record=args.record, decoding=args.decoding,
                      strict=args.strict, **what, **kw, **_own(args))
    original = _as_model(args, original)
    failed = any(s.verification is not None and not s.verification.passed for s in r.steps)
    return _save_recording(c, args, Output(as_json(r), summary.extrapolate_text(r, original),
                                           ok=not (args.strict and failed)))


# ---- command line ----------------------------------------------------------------------------------------

def _common(p: argparse.ArgumentParser, defaults: bool) -> None:
    """Options accepted before and after the subcommand; only the top level holds the defaults, so a value
    given on either side wins."""
    c = CliConfig()
    d = (lambda v: v) if defaults else (lambda v: argparse.SUPPRESS)
    p.add_argument("--target", default=d(c.target), help=f"server address (default {c.target})")
    p.add_argument("--domain", default=d(c.domain), help=f"reacher or nav2d (default {c.domain})")
    p.add_argument("--json", action="store_true", default=d(c.json), help="print machine-readable JSON")
    p.add_argument("--timeout", type=float, default=d(c.timeout), help=f"seconds per call (default {c.timeout:g})")
    p.add_argument("--retries", type=int, default=d(c.retries),
                   help=f"retries while the server is unavailable (default {c.retries})")
    p.add_argument("--tls-ca", default=d(c.tls_ca), help="PEM root certificates: connect with TLS")
    p.add_argument("--tls-cert", default=d(c.tls_cert), help="PEM client certificate (mutual TLS, with --tls-key)")
    p.add_argument("--tls-key", default=d(c.tls_key), help="PEM key of --tls-cert")
    p.add_argument("--token-file", default=d(c.token_file), help="file with the bearer token (or env NUDGE_TOKEN)")
    p.add_argument("--strict", action="store_true", default=d(c.strict),
                   help="adjust, extrapolate: the server refuses text it did not read exactly (short of a sure "
                        "encoder reading), and exit 1 when a verification failed or a sized ask was not met")


def _run_flags(p: argparse.ArgumentParser, verify: bool = True) -> None:
    if verify:
        p.add_argument("--no-verify", dest="verify", action="store_false", help="skip verification")
        p.add_argument("--decoding", choices=("anchored", "plain"), default="anchored",
                       help="anchored (default): start where the trajectory starts; plain: the paper's D(z + v)")
    p.add_argument("--no-record", dest="record", action="store_false", help="write no Rerun recording")
    p.add_argument("--save", metavar="FILE.rrd",
                   help="copy the call's recording from the server to FILE.rrd (open it with rerun FILE.rrd)")
    p.add_argument("--connect", metavar="URL", nargs="?", const="",
                   help="stream the call's recording to a running Rerun viewer (`rerun`, or `rerun --serve-web`): "
                        f"the default {DEFAULT_VIEWER}, a port, or a rerun+http://HOST:PORT/proxy URL")


def _own_flags(p: argparse.ArgumentParser) -> None:
    """--dt, --units, --gymnasium: the trajectory files in the caller's own layout (any number of states)."""
    p.add_argument("--dt", type=float, metavar="SECONDS",
                   help="seconds between the file's states (0: the model's); the trajectory may hold any number of "
                        "states, resampled by the server to the model's, or refused saying why")
    p.add_argument("--units", metavar="UNIT",
                   help="the unit of the file's state fields, one `info` lists (nav2d: cells instead of arena units)")
    p.add_argument("--gymnasium", action="store_true",
                   help="the trajectory files hold Gymnasium Reacher-v5 observations (steps x 10), converted with "
                        "nudge.domains.reacher.from_gymnasium")


def _ask_flags(p: argparse.ArgumentParser, example: str) -> None:
    """--feedback TEXT, or a structured ask instead (--dx/--dy, --unsized, --steps)."""
    p.add_argument("--feedback", help=f'e.g. "{example}"; or a structured ask instead (--dx/--dy)')
    p.add_argument("--dx", type=float, metavar="X",
                   help=f"a sized ask instead of text: the final position moves X right (negative: left), in the "
                        f"domain's display unit ({_display_units()}), met in execution within tolerance")
    p.add_argument("--dy", type=float, metavar="Y",
                   help="... and Y up (negative: down); either one may be left out (0)")
    p.add_argument("--unsized", action="store_true",
                   help="send only the direction of --dx/--dy, at --steps feedback steps")
    p.add_argument("--steps", type=float, metavar="N", help="feedback steps of an --unsized ask (default 1)")


def parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="cli.py", description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter,
                                 epilog=__doc__.split("\n\n", 1)[1])
    _common(ap, defaults=True)
    sub = ap.add_subparsers(dest="command", required=True, metavar="COMMAND")

    def add(name: str, fn, help: str) -> argparse.ArgumentParser:
        p = sub.add_parser(name, help=help, description=help)
        _common(p, defaults=False)
        p.set_defaults(fn=fn)
        return p

    add("info", cmd_info, "served domains, state layouts, vocabularies, model versions, limits")
    p = add("health", cmd_health, "the grpc.health.v1 status (exit 1 unless SERVING)")
    p.add_argument("--service", default="", help="service name to check (default: the whole server)")
    p = add("encode", cmd_encode, "a trajectory's point, or a feedback text's vector and parsed words")
    g = p.add_mutually_exclusive_group()
    g.add_argument("--feedback", help="feedback text to encode")
    g.add_argument("--trajectory", help="trajectory file (.npy/.json); default: the built-in example")
    g.add_argument("--batch", help="a .npy of shape [batch, length, state_dim]: one call, one point each")
    _own_flags(p)
    p = add("adjust", cmd_adjust, "apply feedback (or a structured ask) to a trajectory; verify and record by default")
    _ask_flags(p, "reach higher")
    p.add_argument("--trajectory", help="trajectory file (.npy/.json); default: the built-in example")
    p.add_argument("--batch", help="a .npy of shape [batch, length, state_dim]: one call, one result each")
    p.add_argument("--out", help="write the adjusted trajectory (or batch) to this .npy or .json file")
    p.add_argument("--session", metavar="FILE.json",
                   help="a conversation's turn: the feedback may refer to the earlier turns in FILE ('a bit more', "
                        "'undo', 'no, I meant left'); the first call starts FILE from --trajectory (or the example)")
    p.add_argument("--open-loop", action="store_true",
                   help="keep the first decoding of an unsized feedback when its verification fails (by default "
                        "the server corrects it in execution)")
    _own_flags(p)
    _run_flags(p)
    p = add("session", cmd_session, "show a --session file's turns, or reset it to its start")
    p.add_argument("action", choices=("show", "reset"))
    p.add_argument("--session", metavar="FILE.json", help="the session file")
    p = add("describe", cmd_describe, "the feedback that takes one trajectory to another")
    p.add_argument("--before", help="trajectory file; default: the built-in example")
    p.add_argument("--after", help="trajectory file; default: the built-in example moved by the domain's first example feedback")
    _own_flags(p)
    _run_flags(p, verify=False)
    p = add("extrapolate", cmd_extrapolate, "apply feedback (or a structured ask) scaled by each lambda")
    _ask_flags(p, "move right")
    p.add_argument("--trajectory", help="trajectory file (.npy/.json); default: the built-in example")
    g = p.add_mutually_exclusive_group()
    g.add_argument("--lambdas", type=_lambdas, default=[0.0, 1.0, 2.0], help="comma-separated, default 0,1,2")
    g.add_argument("--range", type=float, nargs=3, metavar=("START", "STOP", "COUNT"),
                   help="COUNT evenly spaced lambdas from START to STOP inclusive")
    _own_flags(p)
    _run_flags(p)
    return ap


def error_line(e: NudgeClientError, target: str, args=None) -> str:
    if e.unreachable:
        return f"cannot reach the nudge server at {target} — start it with `python -m service`"
    if e.method == "Health.Check" and e.code.name == "NOT_FOUND":
        service = getattr(args, "service", "")
        return (f"NOT_FOUND: the server reports no health status for service {service!r}; it knows '' (the "
                f"whole server) and 'nudge.v1.Nudge'")
    return f"{e.code.name}: {e.details}"


def _token(cfg: CliConfig) -> str | None:
    if cfg.token_file:
        return Path(cfg.token_file).read_text().strip()
    return os.environ.get("NUDGE_TOKEN", "").strip() or None


def open_client(cfg: CliConfig) -> NudgeClient:
    """The client ``cfg`` describes: its target, deadline, retries, TLS and token (``clients.mcp`` opens
    its own the same way)."""
    return NudgeClient(cfg.target, timeout=cfg.timeout, retries=cfg.retries, root_certificates=cfg.tls_ca,
                       client_certificate=cfg.tls_cert, client_key=cfg.tls_key, token=_token(cfg))


def _print(text: str) -> None:
    """Print, quietly stopping when the reader went away (``| head``): no BrokenPipeError traceback."""
    try:
        print(text, flush=True)
    except BrokenPipeError:
        # Python would flush stdout again at exit and fail once more: point it at /dev/null first
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())


def main(argv=None) -> int:
    ap = parser()
    args = ap.parse_args(argv)
    # a session file's own domain stands unless --domain was given explicitly
    args.domain_given = any(a == "--domain" or a.startswith("--domain=") for a in (sys.argv[1:] if argv is None else argv))
    try:
        cfg = CliConfig(**{f.name: getattr(args, f.name) for f in fields(CliConfig)}).validate()
    except ValueError as e:
        ap.error(str(e))
    try:
        with open_client(cfg) as c:
            out = args.fn(c, args)
    except NudgeClientError as e:
        print(error_line(e, cfg.target, args), file=sys.stderr)
        return 1
    except ViewerError as e:
        print(f"cli.py {args.command}: {e}", file=sys.stderr)
        return 1
    except (TrajectoryFileError, argparse.ArgumentTypeError, OSError) as e:
        print(f"cli.py {args.command}: {e}", file=sys.stderr)
        return 2
    _print(json.dumps(out.data) if cfg.json else out.text)
    return 0 if out.ok else 1


if __name__ == "__main__":
    sys.exit(main())
