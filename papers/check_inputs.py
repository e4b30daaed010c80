#!/usr/bin/env python3
"""Checks that every paper can be regenerated from a clean clone (issue 22, item 1).

    python3 papers/check_inputs.py        # from anywhere; exit 1 and one line per problem

- every `papers/<name>/` has its `reproduce.sh`;
- every relative file path that a script (.sh, .py), a README or other Markdown file, or a scene
  (.toml) under `papers/*/` or `experiments/*/` mentions is in the clone (`git ls-files`: committed,
  or new and not ignored), unless a script produces it (it lies under `out/` or `target/`, the
  ignored folders);
- no script mentions /tmp, /work, ../shared or an absolute home path: such inputs are not in a
  clone.

A path is a token with a `/` that ends in a file extension or starts at one of the repository's
top-level folders; it is looked up from the repository root and from the mentioning file's folder
(a command that first changes into `experiments/x/` writes `../../papers/...`). Templates (`$out/x`,
`{name}/x`, `*.csv`) and URLs are skipped. Markdown links and images (`](file)`) are looked up from
the file's folder. Python standard library only.
"""
import os
import re
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
SCRIPTS = {".sh", ".py"}
TEXTS = {".md", ".toml"}
PRODUCED = ("out", "target")
DOCS = {"README", "ARCHITECTURE", "LICENSE", "CHANGELOG", "CONTRIBUTING"}  # capitals that are no placeholder
# a run of path characters (the longest: a shorter match inside a template would be a false path)
TOKEN = re.compile(r"(?<![\w$}{*<>%~./@:-])[A-Za-z0-9_./-]+")
# a token followed by one of these continues as a template (`$scene.toml`, `x{n}`, `*.csv`)
TEMPLATE = set("{$*<%")
LINK = re.compile(r"\]\(([^)\s#]+)\)")
EXTENSION = re.compile(r"\.[A-Za-z0-9]{1,5}$")
FORBIDDEN = [
    (re.compile(r"(?<![\w.-])/tmp\b"), "/tmp"),
    (re.compile(r"(?<![\w.-])/work\b"), "/work"),
    (re.compile(r"\.\./shared\b"), "../shared"),
    (re.compile(r"(?<![\w.-])(/home/|/root\b|~/)"), "an absolute home path"),
]


def top_level():
    return {p.name for p in ROOT.iterdir() if not p.name.startswith(".")} | {".ci"}


def in_clone():
    """The files a clean clone has (committed, or new and not ignored: about to be), and their
    folders; without git, whatever is on disk (None)."""
    try:
        out = subprocess.run(["git", "-C", str(ROOT), "ls-files", "--cached", "--others", "--exclude-standard", "-z"],
                             capture_output=True, check=True).stdout.decode()
    except (OSError, subprocess.CalledProcessError):
        return None
    files = {ROOT / f for f in out.split("\0") if f}
    return files | {d for f in files for d in f.parents}


CLONE = in_clone()


def exists(path):
    return path.exists() if CLONE is None else path in CLONE


def produced(path):
    try:
        rel = path.relative_to(ROOT)
    except ValueError:
        return False
    return bool(rel.parts) and rel.parts[0] in PRODUCED


def candidates(token, folder):
    """The token from the root and from the file's folder, `..` folded but links not followed
    (target/venv/bin/python links out of the repository)."""
    return [Path(p) for p in {os.path.normpath(ROOT / token), os.path.normpath(folder / token)}]


def check_path(token, folder, roots):
    """None if the token is not a checked path or is fine, else the reason."""
    token = token.rstrip(".")
    if "/" not in token or token.startswith(("/", "...")) or not token.strip("./"):
        return None
    first = token.lstrip("./").split("/")[0] if not token.startswith("..") else ".."
    if any(c.split(".")[0].isupper() and c.split(".")[0] not in DOCS for c in token.split("/")):
        return None  # a placeholder: RUN_DIR/vtk/X.vtu, experiments/accuracy/SPEC.toml
    if not (EXTENSION.search(token) or first in roots or token.startswith("..")):
        return None
    paths = candidates(token, folder)
    if any(produced(p) for p in paths):
        return None
    # a path, or a stem the text completes (`$scene.toml`, `tests/cli.rs::name` written `tests/cli`)
    if any(exists(p) or any(exists(q) for q in p.parent.glob(p.name + ".*")) for p in paths if p.parent.is_dir()):
        return None
    return f"`{token}` does not exist (not committed, and not under out/ or target/ where a script writes)"


def check_file(path, roots):
    problems = []
    folder = path.parent
    script = path.suffix in SCRIPTS
    for n, line in enumerate(path.read_text(errors="replace").splitlines(), 1):
        where = f"{path.relative_to(ROOT)}:{n}"
        if "http://" in line or "https://" in line:
            line = re.sub(r"https?://\S+", " ", line)
        if script:
            for pattern, what in FORBIDDEN:
                if pattern.search(line):
                    problems.append(f"{where}: mentions {what}, which a clean clone does not have")
        seen = set()
        for m in LINK.finditer(line) if path.suffix == ".md" else []:
            target = m.group(1)
            seen.add(target)
            if ":" in target or target.startswith("/"):
                continue
            p = Path(os.path.normpath(folder / target))
            if not produced(p) and not exists(p):
                problems.append(f"{where}: link `{target}` does not exist")
        for m in TOKEN.finditer(line):
            if m.group(0) in seen or line[m.end():m.end() + 1] in TEMPLATE:
                continue
            why = check_path(m.group(0), folder, roots)
            if why:
                problems.append(f"{where}: {why}")
    return problems


def main():
    roots = top_level()
    problems = []
    folders = sorted(p for d in ("papers", "experiments") for p in (ROOT / d).iterdir() if p.is_dir())
    for folder in folders:
        if folder.parent.name == "papers" and not (folder / "reproduce.sh").is_file():
            problems.append(f"{folder.relative_to(ROOT)}/: no reproduce.sh (the one command that regenerates the paper)")
    files = [f for folder in folders for f in sorted(folder.rglob("*")) if f.is_file()]
    files += sorted(f for d in ("papers", "experiments") for f in (ROOT / d).iterdir() if f.is_file())
    for f in files:
        skip = f == Path(__file__).resolve() or any(part in PRODUCED for part in f.relative_to(ROOT).parts)
        if f.suffix in SCRIPTS | TEXTS and not skip:
            problems += check_file(f, roots)
    for p in problems:
        print(p)
    if problems:
        print(f"{len(problems)} problem(s)", file=sys.stderr)
        return 1
    print(f"checked {len(files)} files in {len(folders)} folders: every input exists")
    return 0


if __name__ == "__main__":
    sys.exit(main())
