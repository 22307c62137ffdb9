#!/usr/bin/env python3
"""Docs.links: every relative link between the project's markdown files resolves.

For each tracked *.md file, each link [text](target) that is not a URL must name a file or folder
of the tree (relative to the file), and a #anchor must be a heading of the target file (GitHub's
slug: lower case, punctuation dropped, spaces to '-'). Source comments that cite a markdown file
by path ("README.md", "services/README.md", ...) must name one that exists. Prints each broken
link as FILE:LINE: TARGET (reason) and exits 1 if there is one."""
import os
import re
import subprocess
import sys

root = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
files = subprocess.run(["git", "-C", root, "ls-files"], capture_output=True, text=True, check=True).stdout.split()
md = [f for f in files if f.endswith(".md")]


def slug(heading):
    s = heading.strip().lower()
    s = s.replace("`", "")
    s = re.sub(r"[^\w\- ]", "", s)
    return s.replace(" ", "-")


def anchors(path):
    out, seen, fence = set(), {}, False
    with open(path, encoding="utf-8") as f:
        for line in f:
            if line.startswith("```"):
                fence = not fence
            if fence:
                continue
            m = re.match(r"^(#{1,6})\s+(.*?)\s*#*\s*$", line)
            if m:
                base = slug(m.group(2))
                n = seen.get(base, 0)
                out.add(base if n == 0 else f"{base}-{n}")
                seen[base] = n + 1
    return out


bad = []
link = re.compile(r"\[[^\]]*\]\(([^)\s]+)\)")
for f in md:
    path = os.path.join(root, f)
    fence = False
    with open(path, encoding="utf-8") as h:
        for no, line in enumerate(h, 1):
            if line.startswith("```"):
                fence = not fence
            if fence:
                continue
            for target in link.findall(line):
                if re.match(r"^[a-z]+:", target):
                    continue  # http:, https:, mailto:
                file_part, _, anchor = target.partition("#")
                dest = os.path.normpath(os.path.join(os.path.dirname(path), file_part)) if file_part else path
                if not os.path.exists(dest):
                    bad.append(f"{f}:{no}: {target} (no such file)")
                    continue
                if anchor and dest.endswith(".md") and anchor not in anchors(dest):
                    bad.append(f"{f}:{no}: {target} (no heading '#{anchor}' in {os.path.relpath(dest, root)})")

# Comments in the code that name a markdown file of the tree by its path.
cite = re.compile(r"\b((?:[\w.-]+/)*[\w.-]+\.md)\b")
for f in files:
    if not re.search(r"\.(cpp|hpp|h|sh|py|yaml|xml|in|cmake|txt|service|target|js)$|(^|/)pamctl$|(^|/)pam-keys$", f):
        continue
    path = os.path.join(root, f)
    try:
        text = open(path, encoding="utf-8").read().splitlines()
    except (UnicodeDecodeError, OSError):
        continue
    for no, line in enumerate(text, 1):
        for name in cite.findall(line):
            if name.startswith("http") or "/" not in name and name not in ("README.md",) and not any(m.endswith("/" + name) or m == name for m in md):
                continue
            here = os.path.normpath(os.path.join(os.path.dirname(path), name))
            if os.path.exists(here) or os.path.exists(os.path.join(root, name)) or any(m.endswith(name) for m in md):
                continue
            bad.append(f"{f}:{no}: {name} (cited, no such markdown file)")

# Comments that cite a section of a markdown file by name: README "Running on a real rig" (the top
# README), tests/README.md, "The store", deploy/README.md ("Ports to open"), common/rig/README.md:
# Calibrating the sensor. A heading of that file must start with the name (case ignored).
def headings(path):
    out, fence = [], False
    with open(path, encoding="utf-8") as f:
        for line in f:
            if line.startswith("```"):
                fence = not fence
            m = None if fence else re.match(r"^#{1,6}\s+(.*?)\s*$", line)
            if m:
                out.append(m.group(1).lower().replace("`", ""))
    return out


section = re.compile(r'(?<![/\w.])((?:[\w.-]+/)*[\w.-]+\.md|README)(?:,|:)?\s+\(?\\?"([^"\\]+)\\?"'
                     r'|(?<![/\w.])((?:[\w.-]+/)*[\w.-]+\.md|README): ([A-Za-z][\w -]*?)(?=[).;,"]|$| \()')
for f in files:
    if f.endswith(".md") or f == "tests/docs/links.py" or not re.search(r"\.(cpp|hpp|h|sh|py|yaml|xml|in|service|target|js)$|(^|/)pamctl$|(^|/)pam-keys$|^tests/fuzz/corpus/", f):
        continue
    try:
        text = open(os.path.join(root, f), encoding="utf-8").read().splitlines()
    except (UnicodeDecodeError, OSError):
        continue
    for no, line in enumerate(text, 1):
        if re.search(r"(README|\.md)[,:]?\s*$", line) and no < len(text):
            # a citation broken across two comment lines: join the next one, without its comment marker
            line = line.rstrip() + " " + re.sub(r"^\s*(//+|#+|\*+|<!--)?\s*", "", text[no])
        for qfile, quoted, bfile, bare in section.findall(line):
            doc, name = (qfile, quoted) if qfile else (bfile, bare)
            if doc == "README":  # a bare README is the top one
                cands = [os.path.join(root, "README.md")]
            else:  # a path from the root, or beside the citing file
                cands = [os.path.join(root, doc), os.path.normpath(os.path.join(root, os.path.dirname(f), doc))]
            target = next((c for c in cands if os.path.isfile(c)), None)
            if target is None:
                continue  # a missing file is reported above
            name = name.strip().lower()
            if name and not any(h.startswith(name) for h in headings(target)):
                bad.append(f"{f}:{no}: section '{name}' of {os.path.relpath(target, root)} (no such heading)")

for b in bad:
    print(b)
print(f"{len(md)} markdown files checked: {'no broken link' if not bad else str(len(bad)) + ' broken'}")
sys.exit(1 if bad else 0)
