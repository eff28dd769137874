"""Join the per-seed records of one experiment into one record, keeping every part as it was written.

    python research/scripts/join_records.py --out DIR/NAME PART...      # PART: a record without .md/.json
    python research/scripts/join_records.py --group DIR [--remove]      # every group of DIR/*_seed<N>.*

A record is a Markdown file and/or its JSON twin (``sb3_plume validate``, ``sb3_plume tables``, the research
scripts). The joined JSON is ``{"joined_by": COMMAND, "parts": {FILE NAME: ITS JSON, ...}}``; the joined Markdown
holds each part's text under a heading with its file name (the part's own headings one level down). Nothing is
recomputed, so no measured number changes. ``--group`` joins the files of DIR whose names differ only in
``_seed<N>`` (a record of the same name without a seed joins them as one more part), writes each group as that
name and, with ``--remove``, deletes the parts; it prints one ``old -> new`` line per part.
"""

from __future__ import annotations

import argparse
import json
import re
import shlex
import sys
from collections import defaultdict
from pathlib import Path

SEED = re.compile(r"_seed\d+")


def demoted(markdown: str) -> str:
    """The Markdown with every heading one level down, so that the parts sit under their file names."""
    return re.sub(r"^(#+) ", r"#\1 ", markdown, flags=re.MULTILINE)


def join(out: Path, parts: list[Path], command: str) -> list[Path]:
    """Write ``out.md`` / ``out.json`` from the parts' .md / .json files; returns the files read."""
    read: list[Path] = []
    for suffix in (".json", ".md"):
        files = [p.with_suffix(suffix) for p in parts if p.with_suffix(suffix).exists()]
        if not files:
            continue
        if suffix == ".json":
            text = json.dumps({"joined_by": command, "parts": {f.name: json.loads(f.read_text()) for f in files}},
                              indent=1) + "\n"
        else:
            title = (f"# {out.name}: {len(files)} records joined\n\nJoined by `{command}`; each part below is "
                     "the file named in its heading, as it was written (its headings one level down).\n")
            text = title + "".join(f"\n## `{f.name}`\n\n{demoted(f.read_text()).strip()}\n" for f in files)
        read += files
        out.with_suffix(suffix).write_text(text)
    return read


def groups(folder: Path) -> dict[str, list[Path]]:
    """Record stems of ``folder`` by their name without ``_seed<N>``; only names with at least one seed."""
    stems: dict[str, set[Path]] = defaultdict(set)
    for f in folder.iterdir():
        if f.suffix in (".md", ".json"):
            stems[SEED.sub("", f.stem)].add(f.with_suffix(""))
    return {key: sorted(parts) for key, parts in stems.items()
            if len(parts) > 1 and any(SEED.search(p.name) for p in parts)}


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, help="the joined record, without .md/.json")
    parser.add_argument("--group", type=Path, help="join every group of per-seed records of this folder")
    parser.add_argument("--remove", action="store_true", help="delete the parts once joined (--group)")
    parser.add_argument("parts", nargs="*", type=Path)
    args = parser.parse_args(argv)
    command = "python research/scripts/join_records.py " + shlex.join(sys.argv[1:] if argv is None else argv)
    if (args.out is None) == (args.group is None):
        parser.error("give either --out with the parts or --group DIR")
    if args.out is not None:
        if not args.parts:
            parser.error("--out needs at least one part")
        for f in join(args.out, args.parts, command):
            print(f"{f} -> {args.out.with_suffix(f.suffix)}")
        return
    for key, parts in sorted(groups(args.group).items()):
        out = args.group / key
        for f in join(out, parts, command):
            print(f"{f} -> {out.with_suffix(f.suffix)}")
            if args.remove and f != out.with_suffix(f.suffix):
                f.unlink()


if __name__ == "__main__":
    main()
