#!/usr/bin/env python3
"""The layering of the code, checked on every #include (ctest `test_layers`).

The library (include/anpc/, src/) is layered from the core up: a part may include its own
headers and those of the parts below it, never one above or beside it. The library includes
nothing of the tool (apps/) and none of the tool's libraries (CLI11, yaml-cpp, nlohmann-json,
pybind11, libcsv): it does no I/O. In the tool, io/ is the bottom (files), plot/ and report/
draw on it, tool/ (the runs and their writers) on them, and cli/ (the commands' flags) is on
top. Only cli/ knows the command line: nothing below it, and nothing of the Python module
(python/src/), includes CLI11 or a header of cli/.

    python3 scripts/check_layers.py [SOURCE_DIR]     # exit 1 and one line per upward include
    python3 scripts/check_layers.py --self-test      # the check flags an upward include
"""

import pathlib
import re
import sys

# The library's parts, lowest first; parts of one rank do not include each other.
# control/predictor.hpp, the model interface the estimator runs on, sits below the estimator,
# which the controllers hold.
LIBRARY_RANKS = {
    "core": 0,
    "nn": 1, "plant": 1, "trajectory": 1, "excitation": 1, "training": 1,
    "control/predictor.hpp": 2,
    "estimation": 3,
    "control": 4,
    "ident": 5,
    "learning": 6, "sim": 6,
    "recipe": 7,
}
TOOL_RANKS = {"io": 0, "plot": 1, "report": 1, "tool": 2, "cli": 3}
COMMAND_LINE = re.compile(r'#include\s*<CLI/|#include\s*"cli/')
# What the library may not include: the tool's parts and its libraries.
TOOL_ONLY = re.compile(r'#include\s*[<"](cli|io|plot|report)/|'
                       r'#include\s*<(CLI|yaml-cpp|nlohmann|pybind11)/|#include\s*<csv\.h>')
INCLUDE = re.compile(r'^\s*#include\s*"([^"]+)"', re.M)


def library_rank(path_in_anpc):
    """The rank of a library file or header named from its part (e.g. 'control/predictor.hpp')."""
    if path_in_anpc in LIBRARY_RANKS:
        return LIBRARY_RANKS[path_in_anpc], path_in_anpc
    part = path_in_anpc.split("/")[0]
    return LIBRARY_RANKS.get(part), part


def problems_of(name, text, kind):
    """The upward includes of the file `name` (its path below include/anpc/, src/ or apps/)."""
    found = []
    if kind == "library":
        rank, part = library_rank(name)
        if rank is None:
            return [f"{name}: in no part of the library's layering (scripts/check_layers.py)"]
        for line in text.splitlines():
            if TOOL_ONLY.search(line):
                found.append(f"{name}: the library includes the tool: {line.strip()}")
        for target in INCLUDE.findall(text):
            if not target.startswith("anpc/"):
                continue
            other_rank, other = library_rank(target[len("anpc/"):])
            if other_rank is None:
                found.append(f"{name}: includes {target}, in no part of the layering")
            elif other != part and other_rank >= rank:
                found.append(f"{name} ({part}, rank {rank}) includes {target} "
                             f"({other}, rank {other_rank}): an include upward or sideways")
    else:
        part = name.split("/")[0]
        rank = TOOL_RANKS.get(part)
        if rank is None:
            return []  # main.cpp, the top
        if part != "cli":
            for line in text.splitlines():
                if COMMAND_LINE.search(line):
                    found.append(f"apps/{name} ({part}) includes the command line: {line.strip()}")
        for target in INCLUDE.findall(text):
            other = target.split("/")[0]
            other_rank = TOOL_RANKS.get(other)
            if other_rank is not None and other != part and other_rank >= rank and other != "cli":
                found.append(f"apps/{name} ({part}) includes {target} ({other}): an include "
                             "upward or sideways")
    return found


def check(source):
    problems = []
    for root, kind in (("include/anpc", "library"), ("src", "library"), ("apps", "tool")):
        base = source / root
        for f in sorted(base.rglob("*.[ch]pp")):
            problems += problems_of(str(f.relative_to(base)), f.read_text(), kind)
    for f in sorted((source / "python" / "src").glob("*.[ch]pp")):
        problems += python_problems_of(f"python/src/{f.name}", f.read_text())
    return problems


def python_problems_of(name, text):
    """The Python module builds on the tool's core alone: no CLI11, no header of cli/."""
    return [f"{name}: the Python module includes the command line: {line.strip()}"
            for line in text.splitlines() if COMMAND_LINE.search(line)]


def self_test():
    upward = problems_of("plant/robot.hpp", '#include "anpc/control/controller.hpp"\n', "library")
    sideways = problems_of("sim/x.cpp", '#include "anpc/learning/y.hpp"\n', "library")
    tool = problems_of("core/types.hpp", '#include "io/error.hpp"\n#include <CLI/CLI.hpp>\n',
                       "library")
    apps = problems_of("io/x.cpp", '#include "tool/common.hpp"\n', "tool")
    flags = problems_of("tool/x.cpp", '#include "cli/flag_checks.hpp"\n', "tool")
    flags += problems_of("report/x.hpp", '#include <CLI/CLI.hpp>\n', "tool")
    python = python_problems_of("python/src/x.cpp", '#include "cli/commands.hpp"\n')
    fine = problems_of("control/x.cpp", '#include "anpc/control/predictor.hpp"\n'
                       '#include "anpc/estimation/state_estimator.hpp"\n', "library")
    fine += problems_of("estimation/x.hpp", '#include "anpc/control/predictor.hpp"\n', "library")
    fine += problems_of("cli/x.cpp", '#include "io/error.hpp"\n#include "anpc/recipe/run.hpp"\n'
                        '#include "tool/track.hpp"\n#include <CLI/CLI.hpp>\n', "tool")
    fine += python_problems_of("python/src/x.cpp", '#include "tool/track.hpp"\n')
    assert len(upward) == 1 and "upward" in upward[0], upward
    assert len(sideways) == 1, sideways
    assert len(tool) == 2 and all("the library includes the tool" in t for t in tool), tool
    assert len(apps) == 1, apps
    assert len(flags) == 2 and all("the command line" in f for f in flags), flags
    assert len(python) == 1 and "command line" in python[0], python
    assert fine == [], fine
    print("check_layers: the self-test flags upward, sideways, tool and command-line includes")


def main():
    if sys.argv[1:] == ["--self-test"]:
        self_test()
        return 0
    source = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else ".")
    problems = check(source)
    for p in problems:
        print(p)
    if not problems:
        print("check_layers: every include of the library and the tool keeps to its layer")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
