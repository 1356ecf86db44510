"""Fuzz: hostile scenario files, expressions, ``--set`` overrides, bounds and names.

Each case runs ``vffnull run`` in a subprocess (time and memory limits, see fuzz.py) and
expects one ``vffnull: error:`` line, exit 2, no traceback and nothing on disk, or, for the
inputs that are valid, a complete output set. No expression or override is ever executed: the
payloads would create a marker file, which must not exist afterwards.

The refused cases are independent, so the module runs them side by side (one per core, see
:func:`fuzz.run_many`) and each test then checks its own case's outcome.
"""

from __future__ import annotations

import subprocess
from pathlib import Path

import pytest
from fuzz import (
    assert_no_traceback,
    assert_user_error,
    check_outputs,
    run,
    run_many,
    scenario_text,
    short_run_args,
    write_case1,
)

MARKER = "vffnull_fuzz_pwned"
PAYLOAD = f"__import__('os').system('touch {MARKER}')"

TOML_CASES = [
    ("syntax", "name = \n[robot\n", "TOML syntax error"),
    ("empty", "", "missing required key"),
    ("unknown-key", scenario_text(duration="10.0\ncolour = 1"), "colour"),
    ("string-for-number", scenario_text(duration='"ten"'), "duration"),
    ("huge-integer", scenario_text(duration="9" * 400), "duration"),
    ("huge-negative-integer", scenario_text(duration="-" + "9" * 400), "duration"),
    ("nan", scenario_text(duration="nan"), "duration"),
    ("below-a-period", scenario_text(duration="0.0004"), "less than one control period"),
    ("inf", scenario_text(duration="inf"), "duration"),
    ("negative-duration", scenario_text(duration="-1.0"), "duration"),
    ("deep-arrays", scenario_text(q0="[" * 200 + "0" + "]" * 200), "deep"),
    ("deep-inline-tables", scenario_text(Kp="{a = " * 60 + "1" + "}" * 60), "deep"),
    ("duplicate-key", scenario_text(duration="10.0\nduration = 2.0"), "TOML"),
    ("huge-file", scenario_text() + "# " + "x" * 2_000_000 + "\n", "larger than the limit"),
    ("nul-character", scenario_text(description='"a\0b"'), "TOML"),
    ("q0-of-strings", scenario_text(q0='["a", "b", "c", "d"]'), "robot.q0"),
]

EXPRESSION_CASES = [
    ("unknown-function", '"foo(t)"', "foo"),
    ("import-payload", f'"{PAYLOAD}"', "not an allowed function"),
    ("attribute", '"t.real"', "not an allowed function"),
    ("lambda", '"(lambda: 1)()"', "not an allowed function"),
    ("string", "\"'a' + 'b'\"", "not an allowed function"),
    ("subscript", '"[1, 2][0]"', "not an allowed function"),
    ("overflow", '"exp(exp(exp(t + 10)))"', "reference.position[1]"),
    ("deep-parentheses", '"' + "(" * 5000 + "t" + ")" * 5000 + '"', "reference.position[1]"),
    ("long-sum", '"' + "+".join(["t"] * 50_000) + '"', "reference.position[1]"),
    ("huge-literal", '"t + ' + "9" * 400 + '"', "reference.position[1]"),
    ("division-by-zero-at-t", '"1/(t - 0.1)"', "t = 0.1 s"),
    ("log-late", '"log(5 - t)"', "log"),
    ("sqrt-of-negative", '"sqrt(0.5 - t)"', "sqrt"),
    ("escape-in-expression", '"t\\u001b[2J"', "reference.position[1]"),
]

OVERRIDE_CASES = [
    ("no-equals", "field.gamma", "KEY=VALUE"),
    ("empty-key", "=1", "override"),
    ("unknown-path", "foo.bar=1", "foo"),
    ("index-out-of-range", "obstacles.5.radius=1", "obstacles"),
    ("negative-index", "obstacles.-1.radius=1", "obstacles"),
    ("bad-value", "field.gamma=[1,", "field.gamma"),
    ("payload-value", f"field.gamma={PAYLOAD}", "field.gamma"),
    ("payload-string-value", f'field.gamma="{PAYLOAD}"', "field.gamma"),
    ("deep-value", "controller.Kp=" + "[" * 100 + "1" + "]" * 100, "controller.Kp"),
    ("huge-integer-value", "controller.Kp=" + "9" * 400, "controller.Kp"),
    ("nan-value", "field.eta0=nan", "field.eta0"),
    ("type-mismatch", 'robot.q0="abc"', "robot.q0"),
    ("escape-in-name", 'name="\\u001b]0;pwned\\u0007"', "name"),
    ("path-into-a-number", "duration.x=1", "duration"),
]

# values a float holds but no controller can use: refused at load, naming the key
RANGE_CASES = [
    ("huge-Kp", "controller.Kp=1e308", "controller.Kp"),
    ("huge-Ks", "controller.Ks=1e308", "controller.Ks"),
    ("huge-K_theta", "controller.K_theta=1e308", "controller.K_theta"),
    ("huge-Kv", "controller.Kv=1e308", "controller.Kv"),
    ("huge-rate", "controller.Kp={rate=1e308}", "rate"),
    ("huge-omega", "controller.Kv={omega=1e200}", "omega"),
    ("gain-beyond-any-rate", "controller.Kp=1e11", "no allowed rate_hz (at most 100000 Hz)"),
    ("far-obstacle", "obstacles.0.position=[1e200, 1e200, 0.0]", "coordinate beyond ±1e+06 m"),
    ("tiny-eta-min", "field.eta_min=1e-300", "saturated force at eta_min is not finite"),
    ("unclosed-array", "robot.q0=[0,1", "is not a TOML array or inline table (Unclosed array"),
    ("huge-gamma", "field.gamma=1e308", "saturated force at eta_min is not finite"),
    ("huge-gravity", "robot.gravity=[0, 0, 1e308]", "robot.gravity: |gravity| = 1e+308"),
    ("urdf-is-a-folder", 'robot.urdf="."', "is a folder, not a URDF file"),
]

BOUND_CASES = [
    ("too-many-ticks", ["duration=2e4"], "ticks"),
    ("far-too-many-ticks", ["duration=1e9"], "ticks"),
    ("dt-below-1us", ["sim.dt=1e-9"], "sim.dt"),
    ("rate-above-100kHz", ["controller.rate_hz=1e6"], "controller.rate_hz"),
    ("rate-below-1Hz", ["controller.rate_hz=0.5"], "controller.rate_hz"),
    ("too-many-substeps", ["controller.rate_hz=1", "sim.dt=1e-5"], "sim"),
    ("log-every-zero", ["sim.log_every=0"], "sim.log_every"),
    ("log-every-huge", ["sim.log_every=" + "9" * 30], "sim.log_every"),
    ("duration-nan", ["duration=nan"], "duration"),
]

NAME_CASES = [
    ("obstacle-slash", 'obstacles.0.name="a/b"', "obstacles[0].name"),
    ("obstacle-backslash", 'obstacles.0.name="a\\\\b"', "obstacles[0].name"),
    ("obstacle-escape", 'obstacles.0.name="disk\\u001b[2J"', "obstacles[0].name"),
    ("obstacle-bidi", 'obstacles.0.name="disk\\u202egnp.exe"', "obstacles[0].name"),
    ("obstacle-newline", 'obstacles.0.name="a\\nvffnull: ok"', "obstacles[0].name"),
    ("obstacle-too-long", 'obstacles.0.name="' + "n" * 65 + '"', "obstacles[0].name"),
    ("obstacle-blank", 'obstacles.0.name="   "', "obstacles[0].name"),
    ("scenario-traversal", 'name="../../etc"', "name"),
    ("scenario-escape", 'name="case\\u001b]2;x\\u0007"', "name"),
]


def _cases() -> dict[str, tuple[str | bytes | None, list[str], str]]:
    """Every refused case: id -> (scenario text, or None for paper case 1; arguments; fragment
    of the error line)."""
    quick = short_run_args()
    cases: dict[str, tuple[str | bytes | None, list[str], str]] = {}
    for name, text, fragment in TOML_CASES:
        # (a file whose duration is the fault runs without --duration, which replaces it)
        own = isinstance(text, str) and "\nduration = 10.0\n" not in text
        args = ["--no-plots", "--no-replay", "--quiet"] if own else quick
        cases[f"toml-{name}"] = (text, ["--out", "out", *args], fragment)
    cases["toml-not-utf8"] = (b'name = "\xff\xfe"\n' + bytes(range(256)), ["--out", "out", *quick],
                              "case.toml")  # fmt: skip
    for name, expr, fragment in EXPRESSION_CASES:
        args = ["--out", "out", "--set", f"reference.position=[3.2, {expr}]"]
        cases[f"expression-{name}"] = (None, [*args, *short_run_args(duration="10")], fragment)
    for name, override, fragment in OVERRIDE_CASES:
        cases[f"override-{name}"] = (None, ["--out", "out", "--set", override, *quick], fragment)
    for name, override, fragment in RANGE_CASES:
        cases[f"range-{name}"] = (None, ["--out", "out", "--set", override, *quick], fragment)
    for name, overrides, fragment in BOUND_CASES:
        sets = [arg for o in overrides for arg in ("--set", o)]
        cases[f"bound-{name}"] = (None, ["--out", "out", *sets, "--quiet"], fragment)
    cases["bound-duration-flag"] = (
        None,
        ["--out", "out", "--duration", "1e12", "--quiet"],
        "ticks",
    )
    for name, override, fragment in NAME_CASES:
        cases[f"name-{name}"] = (None, ["--set", override, *quick], fragment)  # default --out
    return cases


CASES = _cases()


@pytest.fixture(scope="module")
def outcomes(
    tmp_path_factory: pytest.TempPathFactory,
) -> dict[str, tuple[Path, subprocess.CompletedProcess[str]]]:
    """Every case of :data:`CASES` run, side by side: id -> (its folder, the process)."""
    jobs = {}
    for case_id, (text, args, _) in CASES.items():
        folder = tmp_path_factory.mktemp(case_id)
        path = write_case1(folder, text if isinstance(text, str) else None)
        if isinstance(text, bytes):
            path.write_bytes(text)
        jobs[case_id] = (folder, ["run", str(path), *args])
    procs = run_many({k: (folder, args) for k, (folder, args) in jobs.items()}, timeout=120)
    return {k: (jobs[k][0], procs[k]) for k in jobs}


@pytest.mark.parametrize("case_id", list(CASES))
def test_fuzz_refused_input(case_id: str, outcomes) -> None:  # type: ignore[no-untyped-def]
    folder, proc = outcomes[case_id]
    line = assert_user_error(proc, CASES[case_id][2])
    assert "\x1b" not in proc.stderr + proc.stdout, "a raw escape character reached the terminal"
    assert check_outputs(folder / "out") is None
    assert not (folder / "out").exists(), "an output folder was left by a refused run"
    assert not (folder / MARKER).exists(), "a payload was executed"
    assert len(line) < 2000


def test_fuzz_expression_failing_between_checked_ticks_keeps_the_run(tmp_path: Path) -> None:
    """10 s at 1 kHz is checked at a stride of ticks; 1/(t - 0.003) fails at tick 3 only."""
    proc = run(
        "run",
        str(write_case1(tmp_path)),
        "--out",
        "out",
        "--set",
        'obstacles.0.position=[1.8, "2.1 + 1/(t - 0.003)", 0]',
        "--quiet",
        cwd=tmp_path,
    )
    assert_no_traceback(proc)
    assert proc.returncode == 3, proc.stderr
    summary = check_outputs(tmp_path / "out")
    assert summary is not None and summary["status"] == "failed"
    assert "obstacles[0].position[1]" in summary["error"] and "t = 0.003" in summary["error"]
    assert summary["steps"] == 3 and summary["simulated_s"] == pytest.approx(0.003)
    assert "vffnull: run failed:" in proc.stderr and "obstacles[0].position[1]" in proc.stderr


def test_fuzz_description_with_escapes_is_never_printed_raw(tmp_path: Path) -> None:
    proc = run(
        "run",
        str(write_case1(tmp_path)),
        "--out",
        "out",
        "--set",
        'description="\\u001b]0;pwned\\u0007\\u001b[2J<!--<script>"',
        *short_run_args(),
        cwd=tmp_path,
    )
    assert_no_traceback(proc)
    assert proc.returncode == 0, proc.stderr
    assert "\x1b" not in proc.stdout + proc.stderr
    summary = check_outputs(tmp_path / "out")
    assert summary is not None and summary["description"].startswith("\x1b]0;pwned")


def test_fuzz_a_scenario_file_with_a_byte_order_mark_runs(tmp_path: Path) -> None:
    """Some Windows editors start a UTF-8 file with a byte-order mark: read as nothing."""
    path = tmp_path / "case.toml"
    path.write_bytes(b"\xef\xbb\xbf" + write_case1(tmp_path).read_bytes())
    proc = run("run", str(path), "--out", "out", *short_run_args(), cwd=tmp_path)
    assert_no_traceback(proc)
    assert proc.returncode == 0, proc.stderr
