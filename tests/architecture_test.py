#!/usr/bin/env python3
"""The tree's layering against docs/architecture.md.

Reads the component table of docs/architecture.md (its "depends on" column names the project
folders each library includes directly) and every `#include "<folder>/..."` of the sources, and
fails when they differ either way: an include the table does not show, or a dependency the
table shows that no include has. The run-time engine must include nothing of model building
(model/) and no TOML library. Exits 0 when the tree matches, 1 otherwise, naming each
mismatch with a file that shows it.

  tests/architecture_test.py [ROOT]
"""
import os
import re
import sys

FOLDERS = ["engine", "infra", "model", "results", "sweep", "calibrate", "import", "cli"]
INCLUDE = re.compile(r'^\s*#\s*include\s+[<"]([^">]+)[">]', re.M)


def documented(root):
    """{folder: set of project folders it depends on} from the component table."""
    text = open(os.path.join(root, "docs", "architecture.md"), encoding="utf-8").read()
    table = {}
    for line in text.splitlines():
        m = re.match(r"\|\s*`(\w+)/`\s*\(`[\w]+`\)\s*\|.*\|([^|]*)\|\s*$", line)
        if m and m.group(1) in FOLDERS:
            deps = {w for w in re.findall(r"[a-z]+", m.group(2)) if w in FOLDERS}
            if "all" in m.group(2).split():  # "all of the above"
                deps = set(FOLDERS[: FOLDERS.index(m.group(1))])
            table[m.group(1)] = deps
    return table


def actual(root):
    """{folder: {dependency folder: a file that includes it}} and the engine's other includes."""
    deps, engine_system = {}, []
    for folder in FOLDERS:
        deps[folder] = {}
        for dirpath, _, files in os.walk(os.path.join(root, folder)):
            for name in sorted(files):
                if not name.endswith((".h", ".cc")):
                    continue
                path = os.path.join(dirpath, name)
                rel = os.path.relpath(path, root)
                for inc in INCLUDE.findall(open(path, encoding="utf-8").read()):
                    top = inc.split("/")[0]
                    if top in FOLDERS and top != folder:
                        deps[folder].setdefault(top, rel)
                    if folder == "engine" and inc.startswith("toml"):
                        engine_system.append(f"{rel} includes <{inc}>")
    return deps, engine_system


def main():
    root = sys.argv[1] if len(sys.argv) > 1 else os.path.dirname(
        os.path.dirname(os.path.abspath(__file__)))
    doc = documented(root)
    deps, engine_system = actual(root)
    problems = list(engine_system)
    for folder in FOLDERS:
        if folder not in doc:
            problems.append(f"docs/architecture.md: no component row for {folder}/")
            continue
        for dep, where in sorted(deps[folder].items()):
            if dep not in doc[folder]:
                problems.append(f"{where} includes {dep}/, which docs/architecture.md does not list "
                                f"for {folder}/")
        for dep in sorted(doc[folder] - set(deps[folder])):
            problems.append(f"docs/architecture.md lists {dep}/ for {folder}/, but no file of "
                            f"{folder}/ includes it")
    # One way only: a folder's dependencies come before it in FOLDERS' order.
    for folder in FOLDERS:
        for dep, where in deps[folder].items():
            if FOLDERS.index(dep) > FOLDERS.index(folder):
                problems.append(f"{where} includes {dep}/: an arrow back up the layers")
    for p in problems:
        print(p)
    print(f"architecture: {len(problems)} problem(s)")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
