"""The command line, run as a user runs it (a subprocess), checked against the Python API."""

from __future__ import annotations

import csv
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from app import Design, evaluate
from app.io.report import PAPER_MAXIMA_NMM

REPO = Path(__file__).resolve().parent.parent


def run(*args: str, check: bool = True) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "app", *args],
        capture_output=True,
        text=True,
        timeout=120,
        check=check,
    )


def test_report_json_reproduces_the_papers_maxima_within_1_percent():
    rep = json.loads(run("report", "--json").stdout)
    assert set(rep["stiffness_n_per_mm"]) == {"k1", "k4", "k5"}
    assert set(rep["movements"]) == {"mov1", "mov2", "mov3"}
    for key, paper in PAPER_MAXIMA_NMM.items():
        assert rep["max_abs_nmm"][key] == pytest.approx(paper, rel=0.01), key
    # k1 by Eq. 42 with the Sect. 4.3 installation, computed here by hand
    b, c, d0 = 60.5, 30.0, 20.0
    k1 = 121 * 3.3 * 9.81 / (b * c * (1 - d0 / np.hypot(b, c)))
    assert rep["stiffness_n_per_mm"]["k1"] == pytest.approx(k1, rel=1e-12)


def test_report_text_names_units_and_paper_figures():
    out = run("report").stdout
    assert "N*mm" in out and "N/mm" in out and "paper" in out
    assert "FLA-14A-100FB" in out


def test_torques_json_equals_evaluate():
    pose = [0, -15, -5, 15, -45, -100]
    out = json.loads(run("torques", "--dtheta", *map(str, pose), "--json").stdout)
    ev = evaluate(Design.paper(), np.radians(pose))
    s = out["samples"][0]
    np.testing.assert_allclose(s["holding_nmm"], ev.holding[0] * 1e3, rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(s["balanced_nmm"], ev.balanced[0] * 1e3, rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(s["spring_nmm"], ev.spring[0] * 1e3, rtol=1e-12, atol=1e-9)
    assert out["units"]["torque"] == "N*mm"


def test_torques_trajectory_to_csv(tmp_path):
    traj = tmp_path / "t.csv"
    traj.write_text(
        "t,dtheta0,dtheta1,dtheta2,dtheta3,dtheta4,dtheta5\n0,0,0,0,0,0,0\n0.5,1,-2,3,-4,5,-6\n"
    )
    out = tmp_path / "out.csv"
    run("torques", "--trajectory", str(traj), "--out", str(out))
    rows = list(csv.DictReader(out.open()))
    assert len(rows) == 2 and rows[1]["t_s"] == "0.5"
    ev = evaluate(Design.paper(), np.radians([1, -2, 3, -4, 5, -6]))
    # written with 3 decimals of N*mm: within half the last digit
    assert float(rows[1]["balanced_R4_nmm"]) == pytest.approx(ev.balanced[0, 4] * 1e3, abs=5e-4)


BAD_ARGUMENTS = [
    # (arguments, words the one-line message must contain), one or more per command
    (("torques", "--dtheta", "0", "0", "0", "0", "0", "5"), "D5 = 5"),
    (("wearer", "--dtheta", "0", "0", "0", "0", "0", "5"), "D5 = 5"),
    (("wearer", "--rom", "martian"), "rom = 'martian'"),
    (("torques", "--dtheta", "0", "0", "0", "0", "0", "nan"), "D5 = nan"),
    (("torques", "--trajectory", "missing.csv"), "cannot read trajectory missing.csv"),
    (("torques", "--dtheta", "0", "0", "0", "0", "0", "0", "--lowpass", "5"), "--lowpass"),
    (("workspace", "--out", "x.txt"), ".txt"),
    (("workspace", "--n", "0", "--out", "x.csv"), "--n 0"),
    (("workspace", "--n", "10", "--out", "missing_dir/x.csv"), "missing_dir"),
    (("urdf", "--out", "u", "--height", "-1"), "mannequin height = -1.0 m is invalid"),
    (("urdf", "--out", "u", "--height", "3"), "1.4 to 2.1 m"),
    (("report", "--baseline", "nowhere.json"), "nowhere.json"),
    (("report", "--duration", "-1"), "duration"),
    (("report", "--preset", "child"), "preset = 'child' is invalid: expected one of 'female_p5'"),
    (("report", "--springs", "nowhere.csv"), "nowhere.csv"),
    (("report", "--design", "nowhere.json"), "readable design file"),
    (("serve", "--design", "nowhere.json"), "readable design file"),
    (("optimize-springs", "--out", "x.txt"), "--out x.txt is invalid: expected a .json"),
    (("optimize-springs", "--out", "o.json", "--tasks", "workspce"), "'movements', 'workspace'"),
    (("screenshot", "--out", "s.png", "--width", "10"), "--width 10"),
    (("mjcf", "--out", "m", "--height", "3"), "1.4 to 2.1 m"),
    (("osim", "--out", "o", "--design", "nowhere.json"), "readable design file"),
    (("crosscheck", "--n", "-1"), "--n -1"),
    (("study", "--vary", "b4=50:250"), "KEY=LO:HI:N"),
    (("study", "--vary", "zz=1:2:3"), "--vary = 'zz' is invalid: expected one of 'l1'"),
    (("population", "--n", "0"), "--n = 0 is invalid: expected at least 1 person"),
    (("warm-up", "--cache-dir", "/proc/exoproto"), "--cache-dir = '/proc/exoproto' is invalid"),
    # issue 29: a port out of range, a wrong count of numbers: one line, not argparse's usage
    (("serve", "--port", "99999"), "--port 99999 is invalid: expected a port number in 1-65535"),
    (("serve", "--port", "http"), "--port http is invalid: expected a port number in 1-65535"),
    (("torques", "--dtheta", "0", "0", "0", "0", "0"), "--dtheta: expected 6 numbers (dtheta0."),
    (("torques", "--dtheta", *"0000000"), "(dtheta0..dtheta5, deg), got 7"),
    (
        ("wearer", "--dtheta", "0", "0", "0", "0", "0", "x"),
        "6 numbers (dtheta0..dtheta5, deg), got 'x'",
    ),
    (("study", "--vary", "k4=1:2:2", "--tasks"), "--tasks: expected at least 1 task (movements,"),
]


@pytest.mark.parametrize(("args", "needle"), BAD_ARGUMENTS)
def test_bad_arguments_give_one_clear_line_and_exit_2(args, needle, tmp_path):
    env = {**os.environ, "PYTHONPATH": str(REPO)}
    proc = subprocess.run(
        [sys.executable, "-m", "app", *args],
        capture_output=True,
        text=True,
        timeout=60,
        cwd=tmp_path,
        env=env,
    )
    assert proc.returncode == 2, proc.stderr
    assert needle in proc.stderr and "Traceback" not in proc.stderr, proc.stderr
    assert proc.stderr.count("\n") == 1 and proc.stderr.startswith("error: ")  # one line


def test_every_command_is_covered_by_a_bad_argument_test():
    import re

    usage = run("--help").stdout  # "{serve,report,torques,...}" lists the commands
    commands = set(re.search(r"\{([a-z,-]+)\}", usage).group(1).split(","))
    tested = {args[0] for args, _ in BAD_ARGUMENTS}
    assert len(commands) >= 7 and commands <= tested, commands - tested


def test_help_lists_the_commands_of_commands_py_in_order_each_with_its_help_line():
    import re

    from app.cli.commands import COMMANDS

    usage = run("--help").stdout
    listed = re.search(r"\{([a-z,-]+)\}", usage).group(1).split(",")
    assert listed == [c.NAME for c in COMMANDS]
    words = " ".join(usage.split())  # argparse wraps long help lines
    for c in COMMANDS:
        assert callable(c.register) and callable(c.run) and "\n" not in c.HELP, c.NAME
        assert f" {c.NAME} {c.HELP} " in words, c.NAME


def test_building_the_command_line_loads_nothing_heavy():
    # the commands import viser, trimesh, pinocchio, dask or numba inside run() only
    heavy = ("viser", "trimesh", "pinocchio", "dask", "numba", "yourdfpy", "tqdm")
    probe = (
        "import sys\nfrom app.cli.main import build_parser\nbuild_parser()\n"
        f"print(' '.join(m for m in {heavy!r} if m in sys.modules))"
    )
    out = subprocess.run(
        [sys.executable, "-c", probe], capture_output=True, text=True, check=True, cwd=REPO
    )
    assert out.stdout.split() == []


def test_bad_design_file_is_refused_with_key_value_and_range(tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({"d04": 200.0}))
    proc = run("report", "--design", str(bad), check=False)
    assert proc.returncode == 2
    assert "d04" in proc.stderr and "200" in proc.stderr and "sqrt(b4^2 + c4^2)" in proc.stderr


def test_bad_trajectory_is_refused(tmp_path):
    traj = tmp_path / "t.csv"
    traj.write_text("dtheta0,dtheta1,dtheta2,dtheta3,dtheta4,dtheta5\n0,0,nan,0,0,0\n")
    proc = run("torques", "--trajectory", str(traj), check=False)
    assert proc.returncode == 2 and "dtheta2" in proc.stderr and "row 2" in proc.stderr


@pytest.mark.parametrize("suffix", [".csv", ".npz", ".ply"])
def test_workspace_export_matches_the_model(tmp_path, suffix):
    out = tmp_path / f"ws{suffix}"
    run("workspace", "--n", "500", "--out", str(out))
    if suffix == ".npz":
        data = np.load(out)
        q, dth = data["Q_mm"], np.radians(data["dtheta_deg"])
        atol_mm = 1e-9  # binary
    elif suffix == ".csv":
        arr = np.loadtxt(out, delimiter=",", skiprows=1)
        q, dth = arr[:, :3], np.radians(arr[:, 3:9])
        # Q written with 4 decimals of mm; the poses with 6 decimals of a degree move Q by up
        # to (l4 + l5 + ...) ~ 0.7 m x 1e-6 deg in rad ~ 1e-5 mm
        atol_mm = 5e-5 + 2e-5
    else:
        lines = out.read_text().splitlines()
        start = lines.index("end_header") + 1
        assert lines[start - 2 : start] == ["property float z", "end_header"]
        q = np.loadtxt(lines[start:])
        # the PLY has no poses: those of the same seed, read from the .npz export
        run("workspace", "--n", "500", "--out", str(tmp_path / "same.npz"))
        dth = np.radians(np.load(tmp_path / "same.npz")["dtheta_deg"])
        atol_mm = 5e-5  # 4 decimals of mm
    assert q.shape == (500, 3)
    # Q from the chained A matrices for the exported poses
    ev = evaluate(Design.paper(), dth)
    np.testing.assert_allclose(q, ev.kinematics.Q * 1e3, rtol=0, atol=atol_mm)
    assert np.all(dth[:, 5] == 0)  # Fig. 9: th5 fixed


def test_urdf_export_writes_a_loadable_folder(tmp_path):
    out = tmp_path / "u"
    run("urdf", "--out", str(out))
    urdfs = list(out.glob("*.urdf"))
    assert len(urdfs) == 1
    import yourdfpy

    robot = yourdfpy.URDF.load(str(urdfs[0]))
    assert {"R0", "R1", "R2", "R3", "R4", "R5"} <= set(robot.actuated_joint_names)


def test_report_compares_with_the_paper_only_for_the_papers_design_or_when_asked(tmp_path):
    other = tmp_path / "weak.json"
    other.write_text(json.dumps({"k4": 0.1}))
    rep = json.loads(run("report", "--design", str(other), "--json").stdout)
    assert "paper_max_abs_nmm" not in rep and "relative_difference" not in rep
    text = run("report", "--design", str(other)).stdout
    assert "Paper's figures" not in text and "report --paper" in text
    asked = json.loads(run("report", "--design", str(other), "--paper", "--json").stdout)
    assert asked["paper_max_abs_nmm"]["M4b"] == 435.0


def test_report_against_a_baseline_gives_both_designs_and_the_differences(tmp_path):
    other, base = tmp_path / "weak.json", tmp_path / "base.json"
    other.write_text(json.dumps({"k4": 0.1}))
    base.write_text("{}")  # the paper's design, as a file
    rep = json.loads(
        run("report", "--design", str(other), "--baseline", str(base), "--json").stdout
    )
    cmp = rep["baseline"]["peak_balanced"]
    # independent: the two designs evaluated over Mov 1-3 here
    from app.studies.movements import paper_movements

    poses = np.vstack([m.dtheta_rad for m in paper_movements().values()])
    weak = np.abs(evaluate(Design.paper().replace(k4=0.1), poses).balanced).max(axis=0) * 1e3
    paper = np.abs(evaluate(Design.paper(), poses).balanced).max(axis=0) * 1e3
    for j, joint in enumerate(("R0", "R1", "R2", "R3", "R4", "R5")):
        assert cmp["design_nmm"][joint] == pytest.approx(weak[j], rel=1e-12, abs=1e-9)
        assert cmp["baseline_nmm"][joint] == pytest.approx(paper[j], rel=1e-12, abs=1e-9)
        assert cmp["difference_nmm"][joint] == pytest.approx(weak[j] - paper[j], abs=1e-9)
    assert cmp["relative_difference"]["R0"] is None  # the baseline's R0 torque is 0


def test_report_columns_never_run_together(tmp_path):
    # issue 14: "435.0+2341.91%": a large difference must stay apart from the paper's column
    other = tmp_path / "weak.json"
    other.write_text(json.dumps({"k4": 0.1}))
    text = run("report", "--design", str(other), "--paper").stdout
    row = next(line for line in text.splitlines() if line.strip().startswith("M4b"))
    cells = row.split()
    assert cells[0] == "M4b" and len(cells) == 4, row
    assert cells[2] == "435.0" and cells[3].startswith("+") and cells[3].endswith("%")


# ---- issue 21: the terminal guard, the time unit, warnings as one line -------------------------
def _trajectory(tmp_path, rows: int, t_scale: float = 0.01) -> Path:
    lines = ["t,dtheta0,dtheta1,dtheta2,dtheta3,dtheta4,dtheta5"]
    lines += [f"{i * t_scale:g},0,0,0,0,0,{-50 * i / rows:.4f}" for i in range(rows)]
    path = tmp_path / "long.csv"
    path.write_text("\n".join(lines) + "\n")
    return path


def _run_on_a_terminal(*args: str, lines: int = 24) -> tuple[int, str]:
    """Run the CLI with stdout on a pseudo-terminal of ``lines`` lines; (status, stderr)."""
    import pty

    leader, follower = pty.openpty()
    env = {**os.environ, "PYTHONPATH": str(REPO), "LINES": str(lines), "COLUMNS": "100"}
    proc = subprocess.Popen(
        [sys.executable, "-m", "app", *args],
        stdout=follower,
        stderr=subprocess.PIPE,
        text=True,
        env=env,
    )
    os.close(follower)
    chunks = []
    while True:  # drain the terminal so the child never blocks on a full buffer
        try:
            data = os.read(leader, 65536)
        except OSError:
            break
        if not data:
            break
        chunks.append(data)
    err = proc.stderr.read()
    proc.wait(timeout=120)
    os.close(leader)
    return proc.returncode, err


def test_more_rows_than_a_screenful_on_a_terminal_ask_for_out(tmp_path):
    path = _trajectory(tmp_path, 500)
    status, err = _run_on_a_terminal("torques", "--trajectory", str(path))
    assert status == 2
    assert err.strip().splitlines() == [
        "error: 500 rows would fill more than this terminal's 24 lines: write them with "
        "--out FILE.csv, or say --print-all (or pipe the output)"
    ]
    status, err = _run_on_a_terminal("torques", "--trajectory", str(path), "--json")
    assert status == 2 and "--print-all" in err
    status, err = _run_on_a_terminal("torques", "--trajectory", str(path), "--print-all")
    assert status == 0 and "error" not in err


def test_a_few_rows_on_a_terminal_and_any_number_into_a_pipe_print(tmp_path):
    status, err = _run_on_a_terminal("torques", "--trajectory", str(_trajectory(tmp_path, 5)))
    assert status == 0 and err == ""
    piped = run("torques", "--trajectory", str(_trajectory(tmp_path, 500)), "--json")
    assert len(json.loads(piped.stdout)["samples"]) == 500


def test_time_unit_ms_reads_milliseconds_and_the_warning_is_one_line(tmp_path):
    path = _trajectory(tmp_path, 200, t_scale=10.0)  # 100 Hz written in ms, 1990 "s" long
    warned = run("torques", "--trajectory", str(path), "--json")
    lines = warned.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("warning: trajectory ")
    assert "looks like milliseconds" in lines[0] and "--time-unit ms" in lines[0]
    ms = json.loads(run("torques", "--trajectory", str(path), "--json", "--time-unit", "ms").stdout)
    s = json.loads(run("torques", "--trajectory", str(path), "--json", "--time-unit", "s").stdout)
    # the same motion 1000 times faster: velocities x1000 (finite differences are linear in 1/dt)
    v_ms = np.array([p["velocity_deg_s"] for p in ms["samples"]])
    v_s = np.array([p["velocity_deg_s"] for p in s["samples"]])
    np.testing.assert_allclose(v_ms, 1000.0 * v_s, rtol=1e-9, atol=1e-9)
    assert np.abs(v_ms[:, 5]).max() == pytest.approx(50 / 200 / 0.01, rel=1e-6)  # 25 deg/s


# ---- issue 29: a bad port, a wrong count of numbers, what a command wrote ----------------------
def test_a_port_in_use_is_one_line_and_the_process_exits(tmp_path):
    import socket
    import time

    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen()
        port = taken.getsockname()[1]
        t0 = time.perf_counter()
        proc = run("serve", "--port", str(port), check=False)  # run's timeout: a hang fails
        seconds = time.perf_counter() - t0
    assert proc.returncode == 2 and proc.stdout == ""
    assert proc.stderr == (
        f"error: --port {port} is in use on 127.0.0.1: stop what listens there, or give another "
        "--port (1-65535)\n"
    )
    assert seconds < 30  # no server was started: the refusal comes before viser loads


def _counted_flags():
    """(command, flag, action) for every flag of the command line that takes several values."""
    import argparse

    from app.cli.main import build_parser

    sub = next(a for a in build_parser()._actions if isinstance(a, argparse._SubParsersAction))
    for name, parser in sub.choices.items():
        for action in parser._actions:
            if action.nargs not in (None, 0, "?") and action.option_strings:
                yield name, action.option_strings[0], action


def test_every_flag_of_several_values_is_read_by_the_one_counting_action():
    from app.cli.common import CountedValues

    flags = list(_counted_flags())
    # --dtheta (torques, wearer, screenshot) and --tasks (study, population) at least
    assert {(c, f) for c, f, _ in flags} >= {
        ("torques", "--dtheta"), ("wearer", "--dtheta"), ("screenshot", "--dtheta"),
        ("study", "--tasks"), ("population", "--tasks"),
    }  # fmt: skip
    for command, flag, action in flags:
        assert isinstance(action, CountedValues), (command, flag)


@pytest.mark.parametrize(("command", "flag", "action"), list(_counted_flags()))
def test_a_wrong_count_of_values_is_one_line_naming_the_flag_and_the_count(
    command, flag, action, capsys
):
    from app.cli.main import main

    n = (action.count if action.count is not None else action.at_least) - 1
    assert main([command, flag, *["0"] * n]) == 2
    out, err = capsys.readouterr()
    assert out == "" and err == f"error: {flag}: expected {action.expected()}, got {n}\n"
    if flag == "--dtheta":
        assert action.expected() == "6 numbers (dtheta0..dtheta5, deg)"


def test_help_shows_the_six_increments_of_dtheta():
    usage = " ".join(run("torques", "--help").stdout.split())
    assert "--dtheta D0 D1 D2 D3 D4 D5" in usage


WRITING = [
    # (command and flags, the file or folder it writes relative to tmp_path, --json: to stderr)
    (("urdf", "--out", "{d}/u"), "u/exoskeleton_mannequin.urdf"),
    (("mjcf", "--out", "{d}/m", "--no-meshes"), "m/exoskeleton.xml"),
    (("osim", "--out", "{d}/o", "--no-meshes"), "o/exoskeleton.osim"),
    (("workspace", "--n", "50", "--out", "{d}/w.csv"), "w.csv"),
    (("torques", "--dtheta", *"000000", "--out", "{d}/t.csv"), "t.csv"),
    (("wearer", "--dtheta", *"000000", "--out", "{d}/we.csv"), "we.csv"),
    (("optimize-springs", "--ideal", "--out", "{d}/o.json"), "o.json"),
    (("optimize-springs", "--ideal", "--out", "{d}/oj.json", "--json"), "oj.json"),
    (("study", "--vary", "k4=0.5:1:2", "--out", "{d}/s.csv"), "s.csv"),
    (("study", "--vary", "k4=0.5:1:2", "--out", "{d}/sj.csv", "--json"), "sj.csv"),
    (("population", "--n", "20", "--out", "{d}/p.csv"), "p.csv"),
    (("population", "--n", "20", "--out", "{d}/pj.csv", "--json"), "pj.csv"),
]


@pytest.mark.parametrize(("args", "written"), WRITING, ids=lambda v: " ".join(v[:1]))
def test_every_writing_command_says_what_it_wrote(args, written, tmp_path):
    proc = run(*(a.format(d=tmp_path) for a in args))
    path = tmp_path / written
    assert path.is_file()
    said = proc.stderr if "--json" in args else proc.stdout
    lines = [line for line in said.splitlines() if line.startswith("wrote ")]
    assert len(lines) == 1 and str(path) in lines[0], said
    if "--json" in args:
        json.loads(proc.stdout)  # stdout stays one JSON document
    if args[0] == "urdf":  # the meshes beside it, counted
        n = len(list((tmp_path / "u" / "meshes").iterdir()))
        assert n > 10 and lines[0].endswith(f" and {n} mesh files in {tmp_path / 'u' / 'meshes'}")


def test_every_command_with_out_is_among_the_writing_tests():
    import re

    usage = run("--help").stdout
    commands = re.search(r"\{([a-z,-]+)\}", usage).group(1).split(",")
    writes = {c for c in commands if "--out" in run(c, "--help").stdout}
    # screenshot: tests/browser/test_screenshot_cli.py checks its "wrote" line (it needs Chromium)
    assert writes - {"screenshot"} == {args[0] for args, _ in WRITING}
