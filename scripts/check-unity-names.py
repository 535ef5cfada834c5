#!/usr/bin/env python3
"""Checks that no two files of one target define the same private name.

In a unity build (CMake's UNITY_BUILD, on by default) batches of a target's
files are compiled as one translation unit, so what each file keeps private
(anonymous namespaces, `static` at file scope) shares one scope: the same
name twice either fails to compile or, worse, silently overloads, so that a
call resolves to the other file's function. The targets and their files are
read from the build tree's generated unity sources
(CMakeFiles/<target>.dir/Unity/*.cxx), so batches that change as files are
added cannot hide a clash. Aliases with the same meaning in every file
(`namespace fs = std::filesystem;`, `using Json = nlohmann::ordered_json;`)
are allowed. Prints each clash and exits 1 when there is one.
Usage: scripts/check-unity-names.py BUILD_DIR
"""
import collections
import os
import re
import sys
from pathlib import Path

INCLUDE = re.compile(r'^#include "(.+\.(?:cc|cpp))"$')
TYPE = re.compile(r"^(?:template <.*> )?(?:struct|class|enum class|enum|union)\s+(\w+)")
ALIAS = re.compile(r"^(?:using\s+(\w+)\s*=|namespace\s+(\w+)\s*=)\s*(.*);")
DEFINITION = re.compile(
    r"^(?:template <.*> )?(?:(?:static|inline|constexpr|const|thread_local|extern)\s+)*"
    r"[\w:<>,*& ]*?[\s*&]([A-Za-z_]\w*)\s*(?:\(|=|\[|\{|;)")


def private_names(path):
    """{name: alias meaning or None} of the file-private names of `path`."""
    names = {}
    depth = 0  # anonymous namespaces open at the current line
    for line in Path(path).read_text(encoding="utf-8", errors="replace").split("\n"):
        if re.match(r"^namespace \{", line):
            depth += 1
            continue
        if depth and re.match(r"^\}  // namespace$", line):
            depth -= 1
            continue
        if not (depth or line.startswith("static ")) or not line or line[0] in " \t}#/":
            continue
        alias = ALIAS.match(line)
        if alias:
            names[alias.group(1) or alias.group(2)] = alias.group(3).strip()
            continue
        m = TYPE.match(line) or DEFINITION.match(line)
        if m and m.group(1) != "operator":
            names.setdefault(m.group(1), None)
    return names


def unity_sources(root):
    """Every <target>.dir/Unity/*.cxx under CMakeFiles below `root`. os.walk, unlike
    Path.glob, skips a folder that vanishes while it reads: the tests run beside
    this check, and the shared dataset's cleanup removes build/test-fixtures."""
    for folder, _, files in os.walk(root):
        parts = Path(folder).parts
        if len(parts) >= 3 and parts[-1] == "Unity" and parts[-2].endswith(".dir") and parts[-3] == "CMakeFiles":
            for name in sorted(files):
                if name.endswith(".cxx"):
                    yield Path(folder) / name


def main():
    if len(sys.argv) != 2:
        print(__doc__.strip().split("\n")[-1], file=sys.stderr)
        return 2
    targets = collections.defaultdict(set)
    for unity in unity_sources(sys.argv[1]):
        target = unity.parent.parent.name[: -len(".dir")]
        for line in unity.read_text().split("\n"):
            m = INCLUDE.match(line)
            if m:
                targets[target].add(m.group(1))
    clashes = 0
    for target, files in sorted(targets.items()):
        defined = collections.defaultdict(dict)  # name -> {file: alias meaning or None}
        for f in sorted(files):
            for name, meaning in private_names(f).items():
                defined[name][f] = meaning
        for name, where in sorted(defined.items()):
            meanings = set(where.values())
            if len(where) > 1 and (None in meanings or len(meanings) > 1):
                clashes += 1
                print(f"{target}: '{name}' is private to more than one file: {', '.join(sorted(where))}")
    if not targets:
        print("no unity sources under", sys.argv[1], "(a build without AVDET_UNITY_BUILD): nothing to check")
    return 1 if clashes else 0


if __name__ == "__main__":
    sys.exit(main())
