#!/usr/bin/env python3
"""The generated sections of batdeck's pages (docs/results.md, the README), between markers

    <!-- results: NAME begin (written by scripts/results.sh, do not edit) -->
    ...
    <!-- results: NAME end -->

Used by the results_*.py scripts, and from the shell: results_pages.py write PAGE NAME FILE.
"""
import sys
import textwrap
from pathlib import Path


def markers(name):
    return (f"<!-- results: {name} begin (written by scripts/results.sh, do not edit) -->",
            f"<!-- results: {name} end -->")


def section(path, name, body, check=False):
    """Writes BODY between NAME's markers in PATH, or with CHECK fails unless it is there."""
    path = Path(path)
    begin, end = markers(name)
    text = path.read_text(encoding="utf-8")
    if begin not in text or end not in text:
        sys.exit(f"results: {path} has no '{name}' markers")
    head, rest = text.split(begin, 1)
    old, tail = rest.split(end, 1)
    body = body.strip("\n")
    if check:
        if old.strip("\n") != body:
            sys.exit(f"results: the '{name}' figures in {path} are stale; run scripts/results.sh "
                     "(the section's command is on the page)")
        print(f"results: the '{name}' figures in {path} are current")
        return
    path.write_text(f"{head}{begin}\n{body}\n{end}{tail}", encoding="utf-8")
    print(f"results.sh: wrote section '{name}' of {path}")


def wrap(lines):
    """Joins the lines, wrapping prose at 100 columns (table rows and blank lines stay)."""
    out = []
    for line in lines:
        if line.startswith("|") or not line:
            out.append(line)
        else:
            out += textwrap.wrap(line, 100, break_long_words=False, break_on_hyphens=False)
    return "\n".join(out)


if __name__ == "__main__":
    if len(sys.argv) != 5 or sys.argv[1] != "write":
        sys.exit("usage: results_pages.py write PAGE NAME FILE")
    section(sys.argv[2], sys.argv[3], Path(sys.argv[4]).read_text(encoding="utf-8"))
