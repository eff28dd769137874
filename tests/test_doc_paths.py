"""Every repository path that the docs, the results and research indexes, the research findings, the shipped
agents' READMEs and the kept scripts name exists.

What counts as a path: a word that starts with a top-level folder of the repository (``sb3_plume/``, ``docs/``,
``research/`` ...) and every relative Markdown link. Left out, by rule: words with a placeholder in capitals or angle
brackets (``runs/RUN``, ``zoo_configs/ALGO_recipe.yml``, ``<algo>``), which the reader fills in; the file a command
writes (the word after ``--out``, ``--json`` or ``--output``, or an output option's ``default:``); env ids
(``sb3_plume/PlumeTracking-v0``). Run outputs (``runs/...``, ``/tmp/...``) start with no top-level folder and are
never matched. A ``{a,b}`` alternative names each of its paths; a ``*`` pattern must match at least one file.
"""

from __future__ import annotations

import itertools
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
TOP = ("sb3_plume", "zoo_configs", "results", "research", "docs", "scripts", "benchmarks", "examples", "tests", ".ci")
WORD = re.compile(r"(?<![\w/.$-])((?:" + "|".join(re.escape(t) for t in TOP) + r")/[\w./{},*<>-]*[\w}/>])")
LINK = re.compile(r"\]\(([^)\s]+)\)")
PLACEHOLDER = re.compile(r"(?:^|[/_.-])(?!README\b|LICENSE\b)[A-Z][A-Z0-9]*(?:$|[/_.-])|<[^>]*>|-v\d+$")
WRITTEN = re.compile(r"(?:--out|--json|--output)[ =]+([\w./-]*[\w/])|output \(default: ([\w./-]*[\w/])\)")


def documents() -> list[Path]:
    named = [ROOT / "README.md", ROOT / "research" / "README.md", ROOT / "results" / "README.md"]
    named += sorted((ROOT / "research" / "findings").glob("*.md"))
    named += sorted((ROOT / "docs").rglob("*.md")) + sorted((ROOT / "sb3_plume" / "pretrained").glob("*/README.md"))
    named += sorted((ROOT / "scripts").glob("*.sh")) + sorted((ROOT / "scripts").glob("*.py"))
    return named


def expand(word: str) -> list[str]:
    """``a_{x,y}.md`` -> ``a_x.md``, ``a_y.md`` (nested alternatives too); ``a.md,b.md`` -> both."""
    if "," in re.sub(r"\{[^{}]*\}", "", word):
        depth, parts, start = 0, [], 0
        for i, char in enumerate(word):
            depth += {"{": 1, "}": -1}.get(char, 0)
            if char == "," and depth == 0:
                parts.append(word[start:i])
                start = i + 1
        return [p for part in parts + [word[start:]] for p in expand(part)]
    match = re.search(r"\{([^{}]*)\}", word)
    if match is None:
        return [word]
    return list(itertools.chain.from_iterable(
        expand(word[:match.start()] + alternative + word[match.end():]) for alternative in match.group(1).split(",")))


def exists(word: str) -> bool:
    return any(ROOT.glob(word.rstrip("/"))) if "*" in word else (ROOT / word).exists()


def dangling(text: str, folder: Path) -> list[str]:
    """The paths named in ``text`` (a file in ``folder``) that do not exist, each once."""
    written = {w for pair in WRITTEN.findall(text) for w in pair if w}
    missing = []
    for word in WORD.findall(text):
        if PLACEHOLDER.search(word) or word in written:
            continue
        missing += [p for p in expand(word) if not exists(p)]
    for target in LINK.findall(text):
        if re.match(r"[a-z]+:", target) or target.startswith("#"):
            continue
        target = target.split("#")[0]
        if target and not PLACEHOLDER.search(target) and not (folder / target).exists():
            missing.append(target)
    return list(dict.fromkeys(missing))


@pytest.mark.parametrize("document", documents(), ids=lambda p: str(p.relative_to(ROOT)))
def test_every_path_a_document_names_exists(document):
    assert dangling(document.read_text(), document.parent) == []


def test_the_check_finds_a_missing_path_and_a_broken_link():
    text = ("See `results/tables.md`, research/findings/{rl_recipe,speed}.md, `zoo_configs/ALGO_recipe.yml`, "
            "runs/x/model.zip, --out results/made_by_it.md and [docs](docs/cli.md); but `results/no_such_table.md`, "
            "research/findings/{rl_recipe,nothing}.md and [a link](docs/gone.md#part) are not there.")
    assert dangling(text, ROOT) == ["results/no_such_table.md", "research/findings/nothing.md", "docs/gone.md"]
