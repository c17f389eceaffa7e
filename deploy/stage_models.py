"""Copies the serving subset of an artifacts directory into an empty directory, verified: what the model image
holds and what a pod's init container puts under /models.

    python deploy/stage_models.py artifacts /tmp/models      # prints the models' version on its last line

The subset is each domain's ``manifest.json`` and the files it lists (the four graphs, the validation points,
the familiarity calibration), and ``text/`` (the sentence encoder's ``text_manifest.json`` and its files).
Nothing else a training run leaves beside them (ablation and paper runs, the report, ``training.rrd``, logs)
is served, so none of it is copied. Every manifest is loaded and every file's sha256 checked here, before
the copy, and again on the copy: a directory that would not verify at the server's start is never staged.

Needs only numpy (the contract package ``nudge``): the light install or the repository's ``.venv``.
"""

from __future__ import annotations

import argparse
import hashlib
import shutil
import sys
from dataclasses import dataclass
from pathlib import Path

if __package__ in (None, ""):  # run as a script from anywhere: the repository's nudge/ before an installed one
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from nudge import manifest as mf
from nudge.errors import ArtifactError
from nudge.text import manifest as tm


@dataclass(frozen=True)
class StageConfig:
    # the training output: <domain>/manifest.json per domain, and text/
    source: Path
    # where the subset goes; must not exist or be empty
    target: Path
    # refuse a source without the sentence encoder (text/): free-text feedback beyond the grammar needs it
    require_text: bool = True

    def __post_init__(self):
        if not self.source.is_dir():
            raise ArtifactError(f"artifacts directory {self.source} does not exist; train first "
                                "(python -m training all --out DIR)")
        if self.target.exists() and (not self.target.is_dir() or any(self.target.iterdir())):
            raise ArtifactError(f"target {self.target} exists and is not an empty directory")


def served_files(config: StageConfig) -> dict[str, list[str]]:
    """Subdirectory -> the names in it that serving reads (manifest first), each manifest verified."""
    out = {}
    for d in sorted(p for p in config.source.iterdir() if (p / mf.MANIFEST).is_file()):
        m = mf.load(d)
        if m.domain != d.name:
            raise ArtifactError(f"{d} holds an export for domain {m.domain!r}; expected a directory named so")
        out[d.name] = [mf.MANIFEST, *sorted(m.files)]
    if not out:
        raise ArtifactError(f"{config.source} holds no <domain>/{mf.MANIFEST}; train first")
    text = config.source / tm.DIRECTORY
    if (text / tm.MANIFEST).is_file():
        out[tm.DIRECTORY] = [tm.MANIFEST, *sorted(tm.load(text).files)]
    elif config.require_text:
        raise ArtifactError(f"no {tm.DIRECTORY}/{tm.MANIFEST} in {config.source}; run `python -m training text "
                            f"--out {config.source}` (or pass --no-text)")
    return out


def models_version(target: Path, subdirs: list[str]) -> str:
    """A short id of the staged manifests (each names the sha256 of its files): equal directories, equal id."""
    h = hashlib.sha256()
    for name in sorted(subdirs):
        manifest = tm.MANIFEST if name == tm.DIRECTORY else mf.MANIFEST
        h.update(f"{name}/{manifest}\0".encode() + (target / name / manifest).read_bytes())
    return h.hexdigest()[:12]


def stage(config: StageConfig) -> str:
    """Copy and re-verify; returns the models' version."""
    files = served_files(config)
    for subdir, names in files.items():
        (config.target / subdir).mkdir(parents=True, exist_ok=True)
        for name in names:
            shutil.copyfile(config.source / subdir / name, config.target / subdir / name)
    for subdir in files:
        if subdir == tm.DIRECTORY:
            tm.load(config.target / subdir)
        else:
            mf.load(config.target / subdir)
    return models_version(config.target, list(files))


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("source", type=Path, help="the artifacts directory a training run wrote")
    p.add_argument("target", type=Path, help="an empty or new directory")
    p.add_argument("--no-text", action="store_true", help="allow a source without text/ (grammar-only reading)")
    args = p.parse_args(argv)
    try:
        config = StageConfig(args.source, args.target, require_text=not args.no_text)
        version = stage(config)
    except ArtifactError as e:
        print(f"stage_models: {e}", file=sys.stderr)
        return 1
    for d in sorted(p.name for p in config.target.iterdir()):
        print(f"{d}/: {', '.join(sorted(f.name for f in (config.target / d).iterdir()))}")
    print(version)
    return 0


if __name__ == "__main__":
    sys.exit(main())
