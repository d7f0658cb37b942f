"""Malformed command lines (issue 14): one line naming the argument, exit 2, nothing before it.

No warning text, no progress bar and no header may come before the error line: every argument is
checked before any work starts. Most cases run in-process (``main([...])`` with ``capsys``, with
every warning recorded); two run as a real ``python3 -m bipedlab.cli`` subprocess, where numpy's
RuntimeWarnings would reach stderr exactly as a user sees them.
"""

from __future__ import annotations

import io
import json
import os
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest

import bipedlab
from bipedlab.cli import _args, main
from bipedlab.cli import passive as cli_passive

SRC = str(Path(bipedlab.__file__).resolve().parents[1])


def run(capsys, *argv: str) -> tuple[int, str, str, list[str]]:
    """``main(argv)``: exit status, stdout, stderr and the warnings raised on the way."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            code = main(list(argv))
        except SystemExit as exc:  # argparse errors exit through parser.exit
            code = exc.code
    out = capsys.readouterr()
    return code, out.out, out.err, [f"{w.category.__name__}: {w.message}" for w in caught]


def assert_one_line_error(code, out, err, caught, needle: str) -> None:
    assert code == 2, (code, err)
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert len(lines) == 1, err
    assert needle in lines[0], lines[0]
    assert "Traceback" not in err and "Warning" not in err
    assert "%|" not in err and "\r" not in err  # no progress bar
    assert out == ""  # no header, no partial result
    assert not caught, caught


CONT = ["passive", "continue", "simplest", "--param", "slope"]


@pytest.mark.parametrize(
    "argv,needle",
    [
        ([*CONT, "--from", "0.01", "--to", "inf"], "--to"),
        ([*CONT, "--from", "nan", "--to", "0.02"], "--from"),
        ([*CONT, "--from", "0.01", "--to", "0.01"], "--to"),
        # equal after parsing: 0.01 and 0.01 + 1e-19 are the same double
        ([*CONT, "--from", "0.01", "--to", "0.0100000000000000001"], "--to"),
        ([*CONT, "--from", "0.01", "--to", "0.02", "--steps", "0"], "--steps"),
        ([*CONT, "--from", "0.01", "--to", "0.02", "--guess", ""], "--guess"),
        (["passive", "simulate", "compass", "--state", "", "--strides", "2"], "--state"),
        (["passive", "simulate", "compass", "--state", "1,,2,3", "--strides", "2"], "--state"),
        (["passive", "gait", "compass", "--guess", ""], "--guess"),
        (["passive", "gait", "compass", "--guess", "1,2,3,4,5"], "--guess"),
        (["passive", "basin", "compass", "--axes", ""], "--axes"),
        (["passive", "basin", "compass", "--x-range", ""], "--x-range"),
        (["passive", "basin", "compass", "--x-range", "1,0"], "--x-range"),
        (["passive", "basin", "compass", "--executor", "dask", "--scheduler", ""], "--scheduler"),
        # the CLI's basin goes through the engine's backend, which checks the address
        (
            ["passive", "basin", "compass", "--executor", "dask", "--scheduler", "not a url"],
            "scheduler: expected an address",
        ),
        (["passive", "animate", "compass", "--state", ""], "--state"),
        (["passive", "animate", "compass", "--strides", "10000"], "--strides"),
        (["passive", "simulate", "compass", "--strides", "10000000"], "--strides"),
        (["passive", "simulate", "compass", "--strides", "0"], "--strides"),
        # a leading minus is a value, not an option: the slope check answers, not argparse
        (["passive", "gait", "compass", "--slope", "-1e-3"], "slope"),
        (["passive", "gait", "compass", "--out", ""], "--out"),
        (["walk", "--robot", "hansaram7", "--out", ""], "--out"),
        (["robots", "characterise", "hansaram7", "--out", ""], "--out"),
        (["sweep", "examples/toy_grid.toml", "--out", ""], "--out"),
        (["passive", "basin", "compass", "--n", "4", "--workers", "100000"], "workers"),
    ],
)
def test_bad_argument_is_one_line_before_any_work(capsys, argv, needle):
    assert_one_line_error(*run(capsys, *argv), needle)


def test_out_naming_a_file_fails_before_the_work(capsys, tmp_path):
    f = tmp_path / "afile"
    f.write_text("x")
    for argv in (
        ["passive", "gait", "compass", "--out", str(f)],
        ["passive", "simulate", "compass", "--strides", "2", "--out", str(f)],
        ["reproduce", "passive", "--quick", "--out", str(f)],
        ["reproduce", "passive", "--quick", "--out", str(f / "sub")],
        ["reproduce", "passive", "--quick", "--out", "/proc/nope"],
        ["reproduce", "passive", "--quick", "--out", ""],
    ):
        assert_one_line_error(*run(capsys, *argv), "--out")


def test_reproduce_out_holding_a_file_where_the_paper_folder_goes(capsys, tmp_path):
    (tmp_path / "passive").write_text("x")
    assert_one_line_error(
        *run(capsys, "reproduce", "passive", "--quick", "--out", str(tmp_path)), "--out"
    )


def test_negative_first_value_is_the_value_of_the_option(capsys):
    state = "-0.2,0.3,-1.1,-0.4"
    results = []
    for argv in (["--state", state], [f"--state={state}"]):
        code, out, err, caught = run(
            capsys, "passive", "simulate", "compass", *argv, "--strides", "2", "--json"
        )
        assert code == 0, err
        results.append(json.loads(out)["final_state"]["values"])
    assert results[0] == results[1]
    # and the first stride really started from the given state: compare with the library
    from bipedlab.passive import get_model

    direct = get_model("compass").simulate([-0.2, 0.3, -1.1, -0.4], strides=2)
    np.testing.assert_array_equal(results[0], direct.final_state)  # same code path: exact


def test_join_negative_values():
    opts = {"--state", "--guess", "--slope"}
    j = _args.join_negative_values
    assert j(["--state", "-0.2,0.3"], opts) == ["--state=-0.2,0.3"]
    assert j(["--slope", "-1e-3"], opts) == ["--slope=-1e-3"]
    assert j(["--guess", "-.5,1", "--state", "-inf"], opts) == ["--guess=-.5,1", "--state=-inf"]
    # an option after a value option stays an option; flags and unknown options untouched
    assert j(["--state", "--json"], opts) == ["--state", "--json"]
    assert j(["--json", "-1"], opts) == ["--json", "-1"]
    # nothing after `--` is changed
    assert j(["--", "--state", "-1"], opts) == ["--", "--state", "-1"]
    parser_opts = _args.value_options(__import__("bipedlab.cli").cli.build_parser())
    assert {"--state", "--guess", "--x-range", "--from", "--to"} <= parser_opts
    assert "--json" not in parser_opts and "--quick" not in parser_opts


def test_huge_mass_is_one_line(capsys):
    # m_h = 1e300 (and 1e18) overflowed inside the compiled stride (ZeroDivisionError) before
    # the parameter ranges; now the range check answers, naming the parameter
    for value in ("1e300", "1e18"):
        argv = ["passive", "gait", "compass", "--set", f"m_h={value}"]
        assert_one_line_error(*run(capsys, *argv), "m_h: expected")


def test_numerical_failure_is_one_line(capsys, monkeypatch):
    """What the parameter ranges still let through and ends in an ArithmeticError: one line."""

    def overflow(args):
        raise ZeroDivisionError("division by zero")

    monkeypatch.setattr(cli_passive, "_models", overflow)
    assert_one_line_error(*run(capsys, "passive", "models"), "numerical failure (ZeroDivisionError")


def test_bugs_keep_their_traceback(monkeypatch):
    """Only bipedlab's errors and numerical failures become one line; a real bug propagates."""

    def buggy(args):
        raise RuntimeError("a bug")

    monkeypatch.setattr(cli_passive, "_models", buggy)
    with pytest.raises(RuntimeError, match="a bug"):
        main(["passive", "models"])


def test_traceback_switch_reraises(monkeypatch):
    from bipedlab._errors import BipedlabError

    monkeypatch.setenv("BIPEDLAB_TRACEBACK", "1")
    with pytest.raises(BipedlabError):
        main(["passive", "gait", "nosuch"])


def test_simulate_equals_the_library_and_records_only_with_out(capsys, tmp_path):
    """The CLI runs ``PassiveModel.simulate`` with progress; the numbers are the library's."""
    from bipedlab.passive import get_model

    code, out, err, _ = run(capsys, "passive", "simulate", "kneed", "--strides", "8", "--json")
    assert code == 0, err
    d = json.loads(out)
    direct = get_model("kneed").simulate(None, strides=8)
    assert d["strides_completed"] == 8 == direct.strides_completed
    np.testing.assert_array_equal(d["final_state"]["values"], direct.final_state)  # same path
    # total / count instead of np.mean: equal to rounding (1e-12 relative)
    assert d["mean_period"] == pytest.approx(float(np.mean(direct.periods)), rel=1e-12)
    # a fall, with --out: the heel-strike states are recorded (initial state + each heel strike)
    state = "0.2,-0.3048,0.5,0.0"
    code, out, err, _ = run(
        capsys, "passive", "simulate", "compass", "--state", state, "--strides", "5", "--json",
        "--out", str(tmp_path),
    )  # fmt: skip
    assert code == 0, err
    d = json.loads(out)
    fall = get_model("compass").simulate([0.2, -0.3048, 0.5, 0.0], strides=5)
    assert d["status"] == fall.status.value and d["strides_completed"] < 5
    assert d["time_of_failure"] == fall.time_of_failure
    import pandas as pd

    hs = pd.read_csv(tmp_path / "heel_strike_states.csv")
    assert len(hs) == fall.strides_completed + 1


def test_long_simulation_shows_plain_progress_lines(capsys, monkeypatch):
    # stderr is not a terminal under capsys: plain lines, no carriage returns
    import re

    monkeypatch.setattr(_args, "PROGRESS_DELAY_S", 0.0)
    monkeypatch.setattr(_args, "PROGRESS_EVERY_S", 0.0)
    code, out, err, _ = run(capsys, "passive", "simulate", "compass", "--strides", "3000")
    assert code == 0
    lines = err.splitlines()
    assert lines and "\r" not in err
    assert all(re.fullmatch(r"strides: \d+/3000 \(\d+ %\), \d+ s", ln) for ln in lines), lines
    assert lines[-1].startswith("strides: 3000/3000 (100 %)")


def test_progress_timing_when_not_a_terminal():
    t = [0.0]
    stream = io.StringIO()
    p = _args.Progress("rows", stream=stream, clock=lambda: t[0])
    for k, now in enumerate((0.5, 1.5, 2.5, 3.0, 10.0, 18.0, 19.0), start=1):
        t[0] = now
        p(k, 7)
    # silent before PROGRESS_DELAY_S (2 s), then every PROGRESS_EVERY_S (15 s), then the end
    assert stream.getvalue().splitlines() == [
        "rows: 3/7 (43 %), 2 s",
        "rows: 6/7 (86 %), 18 s",
        "rows: 7/7 (100 %), 19 s",
    ]
    # a short run prints nothing at all
    quiet = io.StringIO()
    p = _args.Progress("rows", stream=quiet, clock=lambda: 0.0)
    p(1, 1)
    assert quiet.getvalue() == ""


def _write_figure(path: Path) -> None:
    from matplotlib.figure import Figure

    fig = Figure(figsize=(2, 2))
    fig.add_subplot().plot([0, 1], [0, 1])
    fig.savefig(path)


def test_report_of_only_a_corrupt_metrics_file_is_an_error(capsys, tmp_path):
    (tmp_path / "metrics.json").write_text("{not json")
    assert_one_line_error(*run(capsys, "report", str(tmp_path)), "metrics.json: not valid JSON")
    assert not (tmp_path / "report.html").exists()


def test_report_says_what_it_skipped(capsys, tmp_path):
    (tmp_path / "metrics.json").write_text("{not json")
    (tmp_path / "summary.json").write_bytes(b"\xff\xfe garbage")
    _write_figure(tmp_path / "energy.png")
    code, out, err, _ = run(capsys, "report", str(tmp_path))
    assert code == 0, err
    assert out.strip() == str(tmp_path / "report.html")
    assert err.splitlines() == [
        "bipedlab report: skipped metrics.json: not valid JSON "
        "(Expecting property name enclosed in double quotes at line 1 column 2)",
        "bipedlab report: skipped summary.json: not UTF-8 text",
    ]
    page = (tmp_path / "report.html").read_text()
    assert "Skipped files" in page and "energy.png" in page


def test_subprocess_continue_to_inf_and_negative_state():
    """As a user runs it: real stderr, numpy warnings not captured by pytest."""
    env = {**os.environ, "PYTHONPATH": SRC}
    p = subprocess.run(
        [sys.executable, "-m", "bipedlab.cli", *CONT, "--from", "0.01", "--to", "inf"],
        capture_output=True,
        text=True,
        env=env,
        timeout=60,
    )
    assert p.returncode == 2
    assert p.stderr == "bipedlab: error: --to: expected a finite number, got inf\n"
    p = subprocess.run(
        [sys.executable, "-m", "bipedlab.cli", "passive", "simulate", "compass"]
        + ["--state", "-0.2,0.3,-1.1,-0.4", "--strides", "1", "--json"],
        capture_output=True,
        text=True,
        env=env,
        timeout=60,
    )
    assert p.returncode == 0, p.stderr
    assert p.stderr == "" and json.loads(p.stdout)["strides_completed"] == 1


def test_report_of_a_sweep_with_a_corrupt_part_file_shows_the_other_rows(capsys, tmp_path):
    from bipedlab.sweep import parse_sweep_config, run_sweep

    cfg = parse_sweep_config(
        {
            "name": "toy",
            "task": "toy",
            "fixed": {"noise": 0.1, "fail_above": 0.8},
            "design": {"kind": "grid", "params": {"x": {"start": -1.0, "stop": 1.0, "num": 5}}},
        }
    )
    out = tmp_path / "sweep"
    run_sweep(cfg, out=out, workers=1, progress=False)
    (out / "results" / "part-zzzz.parquet").write_bytes(b"not parquet")
    code, _, err, _ = run(capsys, "report", str(out))
    assert code == 0, err
    lines = err.splitlines()
    assert len(lines) == 1 and lines[0].startswith(
        "bipedlab report: skipped results/part-zzzz.parquet: unreadable (ArrowInvalid"
    ), err
    assert "Results (5 tasks)" in (out / "report.html").read_text()


def test_progress_on_a_terminal_is_a_bar_cleared_by_an_error(monkeypatch):
    class Terminal(io.StringIO):
        def isatty(self) -> bool:
            return True

    monkeypatch.setattr(_args, "PROGRESS_DELAY_S", 0.0)
    stream = Terminal()
    with pytest.raises(ValueError), _args.Progress("rows", stream=stream) as p:
        p(1, 4)
        raise ValueError("stop")
    text = stream.getvalue()
    assert "rows:" in text and "/4 [" in text  # a tqdm bar
    # leave=False: the bar's line is blanked out, so an error line after it starts clean
    segments = [seg for seg in text.split("\r") if seg]
    assert segments[-1].strip() == "" and text.endswith("\r")
