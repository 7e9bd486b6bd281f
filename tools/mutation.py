"""Mutation testing (``make mutation``): mutmut over the QTG code, the actuator kernels and the
feel model, one staged copy of the project per group, and a report of the killed and
surviving mutants.

Groups (:data:`GROUPS`):

- ``qtg``: every module of ``ffstwin.qtg``, against the tests that exercise them.
- ``kernels``: the EHV kernel, the jack servo and the PID sample with the JIT disabled. mutmut
  skips decorated functions, so the staged copy drops the ``@njit`` decorators of these files
  (what ``NUMBA_DISABLE_JIT=1``, also set, does at import) and the tests run the kernels as
  Python; only kernel unit tests are selected (the native library cannot build without JIT).
- ``feel``: the feel model (``controllers/feel.py``).

A surviving mutant is either killed by a new test or argued equivalent in
``tools/mutation_equivalents.toml`` (``"mutant name" = "why no test can tell"``); the report
lists both, and the score counts argued mutants out of the denominator only when listed.

Usage: ``python tools/mutation.py [--group NAME ...] [--max-children N] [--out DIR]
[--paths FILE ...] [--tests FILE ...] [--report-only]``.
Exit 0 when every group meets :data:`REQUIRED_SCORE`, 1 when one does not, 2 when mutmut could
not run.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import re
import shutil
import subprocess
import sys
import time
import tomllib
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
REQUIRED_SCORE = 0.85  # issue 12: >= 85 % killed on qtg/ and on the actuator kernels
EQUIVALENTS = ROOT / "tools" / "mutation_equivalents.toml"
_NJIT = re.compile(r"^\s*@njit(\(.*\))?\s*$")


@dataclass(frozen=True)
class Group:
    """One mutmut run: the files it mutates, the tests it runs, and whether the JIT is off."""

    paths: tuple[str, ...]
    tests: tuple[str, ...]
    jit: bool = True
    pytest_args: tuple[str, ...] = ()


GROUPS = {
    "kernels": Group(
        paths=(
            "src/ffstwin/sim/actuators/hydraulic/kernel.py",
            "src/ffstwin/controllers/jack_servo_kernel.py",
            "src/ffstwin/controllers/pid_kernel.py",
        ),
        tests=(
            "tests/test_hydraulics_kernel.py",
            "tests/test_motion_control_units.py",
            "tests/test_pid_kernel.py",
            "tests/test_ehv_kernel_numerics.py",
            "tests/test_jack_servo_kernel.py",
        ),
        jit=False,
    ),
    "qtg": Group(
        paths=("src/ffstwin/qtg/",),
        # fast unit tests on synthetic records, analytic plants and fakes (each mutant re-runs
        # every selected test that reaches its function: the twin runs would take hours)
        tests=(
            "tests/test_sine_response.py",
            "tests/test_motion_frequency_response.py",
            "tests/test_qtg_report_config_fast.py",
            "tests/test_qtg_report_sections_fast.py",
            "tests/test_part_a_metrics_fast.py",
            "tests/test_qtg_control_dynamics_unit.py",
            "tests/test_qtg_control_static_unit.py",
            "tests/test_qtg_column_metrics_unit.py",
            "tests/test_qtg_motion_metrics_unit.py",
            "tests/test_qtg_motion_tests_unit.py",
            "tests/test_qtg_takeoff_rotation_unit.py",
            "tests/test_qtg_frequency_response_unit.py",
            "tests/test_omct_units.py",
            "tests/test_sine_response_units.py",
            "tests/test_response_metrics_units.py",
        ),
        pytest_args=("-m", "not slow"),
    ),
    "feel": Group(
        paths=("src/ffstwin/controllers/feel.py",),
        tests=(
            "tests/test_feel_units.py",
            "tests/test_feel_and_followers.py",
            "tests/test_column_kernel.py",
            "tests/test_controller_contracts.py",
        ),
    ),
}


def stage(name: str, group: Group, work: Path) -> None:
    """A copy of the project in ``work`` with mutmut's configuration (and the kernels' ``@njit``
    lines dropped when the group runs without the JIT)."""
    if work.exists():
        shutil.rmtree(work)
    work.mkdir(parents=True)
    ignore = shutil.ignore_patterns("__pycache__", "*.nbi", "*.nbc", "*.egg-info")
    shutil.copytree(ROOT / "src", work / "src", ignore=ignore)
    shutil.copytree(ROOT / "tests", work / "tests", ignore=ignore)
    if not group.jit:
        for path in group.paths:
            target = work / path
            lines = target.read_text().splitlines(keepends=True)
            target.write_text("".join(line for line in lines if not _NJIT.match(line)))
    missing = [t for t in group.tests if not (ROOT / t).exists()]
    if missing:  # a silently shorter selection would only lower the score
        raise OSError(f"{name}: no test file {', '.join(missing)}")
    tests = list(group.tests)
    config = {
        "source_paths": ["src"],
        "only_mutate": [p + "*" if p.endswith("/") else p for p in group.paths],
        "pytest_add_cli_args_test_selection": tests,
        "pytest_add_cli_args": ["-q", "-p", "no:cacheprovider", *group.pytest_args],
        "use_git_change_detection": False,
    }
    pyproject = (ROOT / "pyproject.toml").read_text()
    body = "\n".join(f"{k} = {json.dumps(v)}" for k, v in config.items())
    (work / "pyproject.toml").write_text(f"{pyproject}\n[tool.mutmut]\n{body}\n")


def results(work: Path, env: dict[str, str]) -> dict[str, str]:
    """mutant name -> status, as ``mutmut results --all`` reports it."""
    mutmut = Path(sys.executable).with_name("mutmut")
    out = subprocess.run(
        [str(mutmut), "results", "--all", "true"],
        cwd=work,
        env=env,
        capture_output=True,
        text=True,
        check=True,
    ).stdout
    status = {}
    for line in out.splitlines():
        name, sep, value = line.strip().rpartition(": ")
        if sep and name:
            status[name] = value
    return status


_DIFFS = """
import json, sys
from mutmut.mutation.diff_apply import get_diff_for_mutant
print(json.dumps({n: get_diff_for_mutant(n) for n in json.load(sys.stdin)}))
"""


def diffs(work: Path, env: dict[str, str], names: list[str]) -> dict[str, str]:
    """mutant name -> its changed lines (``-old / +new``), from mutmut's own diff."""
    out = subprocess.run(
        [sys.executable, "-c", _DIFFS],
        cwd=work,
        env=env,
        input=json.dumps(names),
        capture_output=True,
        text=True,
        check=True,
    ).stdout
    changed = {}
    for name, text in json.loads(out).items():
        lines = [
            line
            for line in text.splitlines()
            if line[:1] in "+-" and not line.startswith(("+++", "---"))
        ]
        changed[name] = " / ".join(s.strip() for s in lines)
    return changed


def module_of(name: str) -> str:
    return name.split(".x_")[0].split(".xǁ")[0]


def summarise(name: str, status: dict[str, str], argued: dict[str, str], diffs: dict) -> dict:
    killed = sum(1 for s in status.values() if s == "killed")
    survivors = sorted(n for n, s in status.items() if s != "killed")
    equivalent = [n for n in survivors if n in argued]
    open_ = [n for n in survivors if n not in argued]
    total = len(status)
    score = killed / max(total - len(equivalent), 1)
    per_file: dict[str, dict[str, int]] = {}
    for n, s in status.items():
        counts = per_file.setdefault(module_of(n), {})
        counts[s] = counts.get(s, 0) + 1
    return {
        "group": name,
        "mutants": total,
        "killed": killed,
        "argued_equivalent": len(equivalent),
        "survived": len(open_),
        "score": score,
        "passed": score >= REQUIRED_SCORE,
        "per_module": per_file,
        "survivors": [{"name": n, "status": status[n], "diff": diffs.get(n, "")} for n in open_],
        "equivalent": [{"name": n, "why": argued[n], "diff": diffs.get(n, "")} for n in equivalent],
        # argued names of this group's modules that are no longer surviving mutants: killed
        # now, or renumbered by an edit of their function (re-argue or drop them)
        "stale": sorted(
            n for n in argued if module_of(n) in per_file and status.get(n, "killed") == "killed"
        ),
    }


def markdown(summaries: list[dict]) -> str:
    lines = ["# Mutation testing (tools/mutation.py)", ""]
    lines += ["| group | mutants | killed | argued equivalent | surviving | score |"]
    lines += ["| --- | --- | --- | --- | --- | --- |"]
    for s in summaries:
        lines.append(
            f"| {s['group']} | {s['mutants']} | {s['killed']} | {s['argued_equivalent']} | "
            f"{s['survived']} | {100 * s['score']:.1f} % |"
        )
    for s in summaries:
        lines += ["", f"## {s['group']}", "", "| module | " + "killed | survived | other |"]
        lines += ["| --- | --- | --- | --- |"]
        for module, counts in sorted(s["per_module"].items()):
            other = sum(v for k, v in counts.items() if k not in ("killed", "survived"))
            lines.append(
                f"| {module} | {counts.get('killed', 0)} | {counts.get('survived', 0)} | {other} |"
            )
        if s["survivors"]:
            lines += ["", "Surviving:", ""]
            lines += [f"- `{m['name']}` ({m['status']}): `{m['diff']}`" for m in s["survivors"]]
        if s["equivalent"]:
            lines += ["", "Argued equivalent (tools/mutation_equivalents.toml):", ""]
            lines += [f"- `{m['name']}`: {m['why']}" for m in s["equivalent"]]
        if s["stale"]:
            lines += ["", "Stale entries of tools/mutation_equivalents.toml (killed or renamed):"]
            lines += ["", *[f"- `{n}`" for n in s["stale"]]]
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--group", action="append", choices=sorted(GROUPS))
    parser.add_argument("--max-children", type=int, default=os.cpu_count() or 2)
    parser.add_argument("--out", type=Path, default=ROOT / "out" / "mutation")
    parser.add_argument("--report-only", action="store_true", help="re-read the last run's results")
    parser.add_argument(
        "--paths", nargs="+", help="mutate only these files (of the group's), e.g. while tuning"
    )
    parser.add_argument("--tests", nargs="+", help="run these test files instead of the group's")
    args = parser.parse_args(argv)
    if shutil.which("mutmut", path=str(Path(sys.executable).parent)) is None:
        print("ffstwin: mutation: mutmut is not installed (pip install -e '.[test]')")
        return 2
    argued = tomllib.loads(EQUIVALENTS.read_text()) if EQUIVALENTS.exists() else {}
    summaries = []
    for name in args.group or list(GROUPS):
        group = GROUPS[name]
        if args.paths:
            group = dataclasses.replace(group, paths=tuple(args.paths))
        if args.tests:
            group = dataclasses.replace(group, tests=tuple(args.tests))
        work = args.out / name
        env = dict(os.environ)  # mutmut puts mutants/src first on the path itself
        if not group.jit:
            env["NUMBA_DISABLE_JIT"] = "1"
        start = time.monotonic()
        if args.report_only and not (work / "mutants").is_dir():
            print(f"ffstwin: mutation: no earlier {name} run in {work} (run without --report-only)")
            return 2
        if not args.report_only:
            stage(name, group, work)
            args.out.mkdir(parents=True, exist_ok=True)
            try:
                _run(work, env, args.max_children, args.out / f"{name}.log")
            except RuntimeError as exc:
                print(f"ffstwin: mutation: {name}: {exc}")
                return 2
        status = results(work, env)
        changed = diffs(work, env, [n for n, s in status.items() if s != "killed"])
        summary = summarise(name, status, argued, changed)
        summary["seconds"] = round(time.monotonic() - start, 1)
        summaries.append(summary)
        print(
            f"{name}: {summary['killed']}/{summary['mutants']} killed, "
            f"{summary['argued_equivalent']} argued equivalent, {summary['survived']} surviving: "
            f"{100 * summary['score']:.1f} % ({summary['seconds']} s)"
        )
    (args.out / "report.json").write_text(json.dumps(summaries, indent=1))
    (args.out / "report.md").write_text(markdown(summaries))
    print(f"report: {args.out / 'report.md'}")
    return 0 if all(s["passed"] for s in summaries) else 1


def _run(work: Path, env: dict[str, str], max_children: int, log: Path) -> None:
    mutmut = Path(sys.executable).with_name("mutmut")
    with log.open("w") as out:
        code = subprocess.call(
            [str(mutmut), "run", "--max-children", str(max_children)],
            cwd=work,
            env=env,
            stdout=out,
            stderr=subprocess.STDOUT,
        )
    if code != 0:
        tail = log.read_text(errors="replace").strip().splitlines()[-5:]
        raise RuntimeError(f"mutmut run exited {code} (log {log}): " + " | ".join(tail))


def _main() -> int:
    """main, with "could not run" as one line and exit 2 (no traceback)."""
    try:
        return main()
    except subprocess.CalledProcessError as exc:
        tail = (exc.stderr or exc.stdout or "").strip().splitlines()[-1:] or [""]
        print(f"ffstwin: mutation: {exc.cmd[1] if len(exc.cmd) > 1 else exc.cmd} failed "
              f"(no results to read? run without --report-only first): {tail[0]}")  # fmt: skip
    except OSError as exc:
        print(f"ffstwin: mutation: {exc}")
    return 2


if __name__ == "__main__":
    sys.exit(_main())
