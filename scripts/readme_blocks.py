#!/usr/bin/env python3
"""The README's output blocks against the tool's output: the demo's table, the reproduce table
and the Python snippet's printed number; and its tables of the paper's cases against the runs of
`anpc reproduce` (results.json).

Each block follows a marker line `<!-- output: NAME -->` in README.md, each table a marker line
`<!-- table: NAME -->` right below it. `--check` (what tests/docs runs) runs the commands and
fails, naming the first line that differs, when a block or a table's row is not what the tool
gives now; wall times (stage times, the step median, the run's length) and the thread count are
compared as patterns, every number of a result to its last digit (a table's to the digits it
shows). `--write` puts the tool's output into the README.

Usage: scripts/readme_blocks.py --check|--write --tool build/anpc --pythonpath build/python
       [--python /usr/bin/python3]
"""

import argparse
import json
import os
import re
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

# Text that moves with the machine's load: compared as a pattern, not as text.
TIMINGS = [
    (r"step median [0-9.]+ us", "step median * us"),
    (r"\([0-9.]+ s\)$", "(* s)"),
    (r" in [0-9.]+ s\b", " in * s"),
    (r"on [0-9]+ threads?", "on * threads"),
]


def masked(line):
    for pattern, mask in TIMINGS:
        line = re.sub(pattern, mask, line)
    return line


def run(args, cwd, env=None):
    """What a terminal shows: stdout and stderr in the order written."""
    done = subprocess.run(args, cwd=cwd, env=env, stdout=subprocess.PIPE,
                          stderr=subprocess.STDOUT, text=True)
    if done.returncode != 0:
        sys.exit(f"readme_blocks: {' '.join(map(str, args))} exited with {done.returncode}:\n"
                 f"{done.stdout}")
    return done.stdout


def demo(tool, scratch, _, __):
    # scripts/demo.sh, with its output folder in the scratch folder.
    out = scratch / "demo"
    text = run([tool, "track", "--scenario", "configs/lemniscate.yaml", "--horizon", "5", "--out",
                out], ROOT)
    text = text.replace(str(out), "out/demo")
    return text + ("figures: out/demo/figures/*.png (and .svg)\n"
                   "report:  out/demo/report.html (open it in a browser; it needs no network)\n")


def reproduce(tool, scratch, _, __):
    out = scratch / "reproduce"  # its results.json gives the tables
    text = run([tool, "reproduce", "--out", out], ROOT).replace(str(out), "out/reproduce")
    # Off a terminal each stage prints its start and its progress too; the README shows the
    # line a terminal keeps, the stage's last.
    progress = re.compile(r"\[\d+/\d+\] [^:]+(: \d+/\d+ .*)?")
    return "".join(line for line in text.splitlines(keepends=True)
                   if not progress.fullmatch(line.rstrip("\n")))


def python_snippet(tool, scratch, pythonpath, python):
    # The block above the marker is the snippet; its output is the number in its comment.
    code = blocks(read_readme())["python"].code
    env = dict(os.environ, PYTHONPATH=str(pythonpath))
    return run([python, "-c", code], ROOT, env)


RUNS = {"demo": demo, "reproduce": reproduce, "python": python_snippet}


def cases(scratch):
    """(scenario, N) -> the case of `anpc reproduce`'s results.json (with the paper's MSE) and
    its run's metrics.json (runs/SCENARIO-nN/)."""
    out = scratch / "reproduce"
    results = json.loads((out / "results.json").read_text())
    found = {}
    for c in results["cases"]:
        run = out / "runs" / f"{c['scenario']}-n{c['horizon']}" / "metrics.json"
        found[c["scenario"], c["horizon"]] = {**json.loads(run.read_text()), **c}
    return found


def paper_mse_rows(scratch):
    """'Results against the paper': the MSE per case, ours beside the paper's, N = 1 and 5."""
    c = cases(scratch)

    def ours(m):
        return "(" + ", ".join(f"{m[k]:.5f}" for k in ("x", "y", "theta")) + ")"

    def paper(m):  # the paper's figures, to the 0.0001 it gives
        return "(" + ", ".join(f"{m[k]:.4f}" for k in ("x", "y", "theta")) + ")"

    return [f"| {name} | {ours(c[name, 1]['mse'])} | {paper(c[name, 1]['paper_mse'])} | "
            f"{ours(c[name, 5]['mse'])} | {paper(c[name, 5]['paper_mse'])} |"
            for name in ("lemniscate", "square")]


def paper_after_rows(scratch):
    """'Results against the paper': after the transient, per case."""
    rows = []
    for (name, n), m in sorted(cases(scratch).items()):
        rms = m["rms_after_transient"]
        rows.append(f"| {name} | {n} | {1e3 * rms['x']:.2f}, {1e3 * rms['y']:.2f}, "
                    f"{rms['theta']:.3f} | {1e3 * m['max_position_error_between_samples']:.1f} / "
                    f"{1e3 * m['max_position_error_at_samples_after_transient']:.1f} | "
                    f"{m['velocity_reversals_whole_run']} | {m['peak_speed_mps']:.3f} |")
    return rows


TABLES = {"paper-mse": paper_mse_rows, "paper-after": paper_after_rows}


def tables(readme):
    """NAME -> (first, end) lines of the body rows of the table above `<!-- table: NAME -->`."""
    lines = readme.split("\n")
    found = {}
    for i, line in enumerate(lines):
        m = re.fullmatch(r"<!-- table: ([\w-]+) -->", line.strip())
        if m:
            start = i
            while start > 0 and lines[start - 1].startswith("|"):
                start -= 1
            found[m.group(1)] = (start + 2, i)  # below the header and its rule
    missing = set(TABLES) - set(found)
    if missing:
        sys.exit(f"readme_blocks: README.md has no table marker for {sorted(missing)}")
    return found


class Block:
    def __init__(self, name, start, end, text, code):
        self.name, self.start, self.end, self.text, self.code = name, start, end, text, code


def read_readme():
    return (ROOT / "README.md").read_text()


def blocks(readme):
    """NAME -> the fenced block after `<!-- output: NAME -->` (for python: the fenced code block
    before the marker, whose last comment holds the printed value)."""
    lines = readme.split("\n")
    found = {}
    for i, line in enumerate(lines):
        m = re.fullmatch(r"<!-- output: (\w+) -->", line.strip())
        if not m:
            continue
        name = m.group(1)
        if name == "python":
            end = i - 1
            while not lines[end].startswith("```"):
                end -= 1
            start = end - 1
            while not lines[start].startswith("```"):
                start -= 1
            code = "\n".join(lines[start + 1:end])
            found[name] = Block(name, start + 1, end, code, code)
            continue
        start = i + 1
        while not lines[start].startswith("```"):
            start += 1
        end = start + 1
        while not lines[end].startswith("```"):
            end += 1
        found[name] = Block(name, start + 1, end, "\n".join(lines[start + 1:end]) + "\n", None)
    missing = set(RUNS) - set(found)
    if missing:
        sys.exit(f"readme_blocks: README.md has no marker for {sorted(missing)}")
    return found


def printed_value(code):
    """The snippet's comment on its print line: '# 0.0015..., as metrics.json' -> '0.0015...'."""
    for line in code.split("\n"):
        if line.startswith("print("):
            return re.search(r"#\s*(\S+?),?\s", line + " ").group(1)
    sys.exit("readme_blocks: the Python snippet has no print line")


def difference(what, how, want, got, source):
    """The message for the first line where the README's `want` and `got` differ."""
    k = next((k for k, (w, g) in enumerate(zip(want, got)) if w != g), min(len(want), len(got)))
    return (f"{what} {k + 1} {how}:\n"
            f"  README: {want[k] if k < len(want) else '(none)'}\n"
            f"  {source + ':':<7} {got[k] if k < len(got) else '(none)'}")


def main():
    parser = argparse.ArgumentParser()
    mode = parser.add_mutually_exclusive_group(required=True)
    mode.add_argument("--check", action="store_true")
    mode.add_argument("--write", action="store_true")
    parser.add_argument("--tool", required=True, type=Path)
    parser.add_argument("--pythonpath", required=True, type=Path)
    parser.add_argument("--python", default=sys.executable,
                        help="the interpreter the module was built for (default: this one)")
    a = parser.parse_args()
    tool = a.tool.resolve()
    readme = read_readme()
    found = blocks(readme)
    failures = []
    table_lines = tables(readme)
    with tempfile.TemporaryDirectory() as scratch:
        outputs = {name: RUNS[name](tool, Path(scratch), a.pythonpath.resolve(), a.python)
                   for name in RUNS}
        rows = {name: TABLES[name](Path(scratch)) for name in TABLES}
    lines = readme.split("\n")
    # From the end of the file up, so that a rewritten part leaves the lines above in place.
    parts = [(found[n].start, "block", n) for n in found] + \
        [(table_lines[n][0], "table", n) for n in table_lines]
    for _, kind, name in sorted(parts, reverse=True):
        if kind == "table":
            first, end = table_lines[name]
            want, got = lines[first:end], rows[name]
            if want != got:
                failures.append(difference(f"table {name}: row", "differs from the runs", want,
                                           got, "runs"))
                lines[first:end] = got
            continue
        block, output = found[name], outputs[name]
        if name == "python":
            want, got = printed_value(block.code), output.strip()
            if want != got:
                failures.append(f"python: the snippet prints {got}, the README says {want}")
                code = block.code.split("\n")
                for k, line in enumerate(code):
                    if line.startswith("print("):
                        code[k] = line.replace(want, got)
                lines[block.start:block.end] = code
            continue
        want = [masked(x) for x in block.text.rstrip("\n").split("\n")]
        got_lines = output.rstrip("\n").split("\n")
        got = [masked(x) for x in got_lines]
        if want != got:
            failures.append(difference(f"{name}: line", "of the block differs from the tool's "
                                       "output", want, got, "tool"))
            lines[block.start:block.end] = got_lines
    if a.write:
        (ROOT / "README.md").write_text("\n".join(lines))
        print(f"readme_blocks: {len(failures)} block(s) rewritten")
        return 0
    for f in failures:
        print(f, file=sys.stderr)
    if failures:
        print("readme_blocks: run scripts/readme_blocks.py --write to take the tool's output",
              file=sys.stderr)
        return 1
    print(f"readme_blocks: {len(found)} blocks and {len(table_lines)} tables match the tool's "
          "output")
    return 0


if __name__ == "__main__":
    sys.exit(main())
