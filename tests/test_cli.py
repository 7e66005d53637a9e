"""The command line fails cleanly: one line naming the option or key, before computing."""

import json
import os
import signal
import socket
import stat
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest
from click.testing import CliRunner

from icegallop.cli import main

EXAMPLE = Path(__file__).parents[1] / "examples" / "benchmark.toml"


def _one_line_error(result, code=2, *needles):
    assert result.exit_code == code, result.output
    lines = result.output.strip().splitlines()
    assert len(lines) == 1, result.output
    for n in needles:
        assert n in lines[0], lines[0]
    return lines[0]


def _run(args, **kw):
    return CliRunner().invoke(main, args, **kw)


def test_unwritable_outputs_are_refused_before_the_run(tmp_path):
    blocker = tmp_path / "a-file"
    blocker.write_text("")
    t0 = time.perf_counter()
    # a directory that cannot exist (its parent is a file): refused at once, not after the run
    r = _run(["simulate", "benchmark", "--wind", "20", "--out", str(blocker / "run.nc")])
    _one_line_error(r, 2, "--out", "cannot write")
    r = _run(["simulate", "benchmark", "--wind", "20", "--plot", str(blocker / "run.png")])
    _one_line_error(r, 2, "--plot")
    r = _run(["sweep", "benchmark", "-a", "static", "--out", str(blocker)])
    _one_line_error(r, 2, "--out", "not a directory")
    r = _run(["benchmark", "--quick", "--out", str(blocker / "x")])
    _one_line_error(r, 2, "--out")
    assert time.perf_counter() - t0 < 20  # nothing was computed (an 800 s run takes minutes)


def test_output_types_are_checked(tmp_path):
    r = _run(["simulate", "benchmark", "--wind", "20", "--out", str(tmp_path / "run.txt")])
    _one_line_error(r, 2, "--out", ".csv", ".nc")
    r = _run(["static", "benchmark", "--plot", str(tmp_path / "fig.xyz")])
    _one_line_error(r, 2, "--plot", ".png")


def test_csv_output_is_csv(tmp_path):
    out = tmp_path / "run.csv"
    r = _run(["simulate", "benchmark", "--wind", "16", "--duration", "2", "--dt", "0.01",
              "--out", str(out), "--no-progress"])
    assert r.exit_code == 0, r.output
    lines = out.read_text().splitlines()
    assert lines[0].split(",")[:4] == ["time_s", "quarter_vertical_m", "quarter_horizontal_m",
                                       "quarter_rotation_deg"]
    # 2 s at the default 0.05 s output step: 41 rows of 7 numbers after the header
    assert len(lines) == 42 and all(len(ln.split(",")) == 7 for ln in lines[1:])
    assert float(lines[-1].split(",")[0]) == pytest.approx(2.0)


def test_result_files_are_readable_by_others(tmp_path):
    out = tmp_path / "run.nc"
    old = os.umask(0o022)
    try:
        r = _run(["simulate", "benchmark", "--wind", "16", "--duration", "1", "--dt", "0.01",
                  "--out", str(out), "--no-progress"])
    finally:
        os.umask(old)
    assert r.exit_code == 0, r.output
    assert stat.S_IMODE(out.stat().st_mode) == 0o644  # an ordinary file, not mkstemp's 0600


def _case(tmp_path, old, new):
    text = EXAMPLE.read_text()
    assert old in text
    p = tmp_path / "case.toml"
    p.write_text(text.replace(old, new, 1))
    return str(p)


@pytest.mark.parametrize(("old", "new", "key", "words"), [
    ("separation = 0.4", "separation = true", "bundle.separation", "a boolean"),
    ("area = 0.000481", 'area = "0.000481"', "conductor.area", "a string"),
    ("length = 400.0", "length = 1e6", "span.length", "longer than any"),
    ("tension = 26094.0", "sag = 0.001", "span.sag", "beyond any conductor"),
    ("tension = 26094.0", "tension = 9.6e7", "span.tension", "beyond any conductor"),
    ("19.0, 20.0]", "19.0, 80.0]", "wind.speeds", "80 m/s"),
    ("ratios = [0.005, 0.005]", 'ratios = [0.005, "0.005"]', "damping.ratios[1]", "a string"),
])
def test_implausible_input_names_the_key(tmp_path, old, new, key, words):
    r = _run(["modes", _case(tmp_path, old, new)])
    _one_line_error(r, 2, key, words)


def test_a_case_without_ice_is_refused_with_a_hint(tmp_path):
    text = EXAMPLE.read_text()
    start = text.index("[ice]")
    end = text.index("[wind]")
    p = tmp_path / "noice.toml"
    p.write_text(text[:start] + text[end:])
    r = _run(["modes", str(p)])
    _one_line_error(r, 2, "ice: missing section", "coefficients")


def test_stability_options_are_checked_and_onsets_below_the_range_are_found():
    _one_line_error(_run(["stability", "benchmark", "--max-frequency", "0"]), 2,
                    "--max-frequency")
    r = _run(["stability", "benchmark", "--speeds", "20", "--json"])
    assert r.exit_code == 0, r.output
    d = json.loads(r.output)
    # 20 m/s is already unstable: the onset is found on the way up from zero wind (between
    # lead-in speeds 2 m/s apart), not reported as 20 m/s; the full sweep gives 13.98 m/s
    # and interpolating over 2 m/s instead of 1 m/s moves it by less than 0.1 m/s
    assert d["onset_below_range"] and d["onset_speed_m_s"] == pytest.approx(13.98, abs=0.1)
    lo, hi = d["onset_bracket_m_s"]
    assert lo < d["onset_speed_m_s"] < hi < 20.0
    r = _run(["stability", "benchmark", "--speeds", "20"])
    assert "below the first requested speed" in r.output


def test_cases_json_describes_the_builtins():
    r = _run(["cases", "--json"])
    d = json.loads(r.output)
    names = {c["name"]: c for c in d["cases"]}
    assert names["benchmark"]["ice_angle_deg"] == -10.0
    assert "400 m" in names["benchmark"]["description"]
    tables = {t["name"]: t["description"] for t in d["tables"]}
    assert "RECONSTRUCTED" in tables["triangular"]


def test_unreachable_or_wrong_dask_schedulers_give_one_line(tmp_path):
    args = ["sweep", "benchmark", "-a", "static", "--out", str(tmp_path / "s")]
    _one_line_error(_run([*args, "--scheduler", "not an address"]), 2, "--scheduler",
                    "tcp://HOST:PORT")
    with socket.socket() as s:  # a free port on loopback that nothing listens on
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    t0 = time.perf_counter()
    _one_line_error(_run([*args, "--scheduler", f"tcp://127.0.0.1:{port}"]), 2,
                    "--scheduler", "cannot use")
    assert time.perf_counter() - t0 < 30  # the connection timeout, not a hang

    # a service that is not Dask: it answers with HTTP
    server = socket.socket()
    server.bind(("127.0.0.1", 0))
    server.listen()

    def answer():
        try:
            while True:
                conn, _ = server.accept()
                conn.sendall(b"HTTP/1.1 400 Bad Request\r\nContent-Length: 0\r\n\r\n" * 64)
                conn.close()
        except OSError:
            return

    threading.Thread(target=answer, daemon=True).start()
    try:
        line = _one_line_error(_run([*args, "--scheduler",
                                     f"tcp://127.0.0.1:{server.getsockname()[1]}"]),
                               2, "--scheduler")
        assert "EiB" not in line
    finally:
        server.close()


def test_a_different_sweep_in_a_folder_says_what_differs(tmp_path):
    out = str(tmp_path / "s")
    base = ["sweep", "benchmark", "-a", "simulate", "--speeds", "16", "--duration", "1",
            "--dt", "0.01", "--out", out, "--workers", "1", "--no-progress"]
    assert _run(base).exit_code == 0
    changed = [a if a != "1" or i != base.index("--duration") + 1 else "2"
               for i, a in enumerate(base)]
    line = _one_line_error(_run(changed), 2, "--out", "holds a different sweep")
    assert "duration 1.0 here, 2.0 asked" in line


def test_sweep_prints_its_results():
    r = _run(["sweep", "benchmark", "-a", "stability", "--speeds", "12:16:2", "--json",
              "--out", str(Path(os.environ.get("TMPDIR", "/tmp")) / f"stab-{os.getpid()}"),
              "--workers", "1", "--no-progress"])
    assert r.exit_code == 0, r.output
    d = json.loads(r.output)
    (row,) = d["results"]
    assert row["ice_angle_deg"] == -10.0
    assert row["onset_speed_m_s"] == pytest.approx(13.98, abs=0.05)


def _interrupt(args, wait_for, after=1.0, timeout=120):
    proc = subprocess.Popen([sys.executable, "-m", "icegallop.cli", *args],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.time() + timeout
    while time.time() < deadline and not wait_for():
        time.sleep(0.1)
    time.sleep(after)
    t0 = time.time()
    proc.send_signal(signal.SIGINT)
    _out, err = proc.communicate(timeout=60)
    return proc.returncode, err, time.time() - t0


def test_ctrl_c_inside_a_run_ends_with_one_line(tmp_path):
    flag = tmp_path / "started"
    # the run shows progress only on a terminal; wait until it is well inside the stepper
    code, err, took = _interrupt(
        ["simulate", "benchmark", "--wind", "20", "--duration", "800", "--dt", "0.001",
         "--out", str(tmp_path / "run.nc")],
        lambda: flag.exists() or time.sleep(6) or flag.write_text("x"), after=0.0)
    assert code == 130, err
    assert err.strip().splitlines() == ["icegallop: error: interrupted (nothing unfinished "
                                        "was written)"]
    assert took < 5 and not (tmp_path / "run.nc").exists()


def test_ctrl_c_stops_a_sweep_at_once(tmp_path):
    out = tmp_path / "sweep"
    code, err, took = _interrupt(
        ["sweep", "benchmark", "-a", "simulate", "--speeds", "14:20:1", "--duration", "400",
         "--dt", "0.001", "--workers", "2", "--no-progress", "--out", str(out)],
        lambda: (out / "manifest.json").exists(), after=4.0)
    assert code == 130, err
    assert "interrupted" in err and "Traceback" not in err, err
    # the queued cases were not computed: the workers were stopped, not drained
    assert took < 10
    assert not list((out / "cases").glob("*.nc"))


def test_ctrl_c_stops_the_benchmark_within_two_seconds(tmp_path):
    # 10 s into `benchmark --quick` the main process is in its analyses and its thread
    # drives the time-domain workers: both stop (before, the analyses all ran on: 37 s),
    # the workers are killed, and the one line says what is kept
    out = tmp_path / "bench"
    code, err, took = _interrupt(["benchmark", "--quick", "--out", str(out)], lambda: True,
                                 after=10.0)
    assert code == 130, err
    assert took < 2.0, (took, err)
    assert "Traceback" not in err, err
    last = err.strip().splitlines()[-1]
    assert last.startswith("icegallop: error: interrupted"), err
    assert not (out / "report.html").exists() and not (out / "summary.json").exists()


def test_every_command_is_listed_and_loaded_on_demand():
    # the group imports a command's module only when the command is asked for: every
    # module's commands must be in its table (else the command would vanish from the
    # CLI), and `modes` must not pull in the time domain, xarray or the web app
    import importlib
    import pkgutil

    import icegallop.cli as cli
    from icegallop.cli.group import COMMANDS

    for mod in pkgutil.iter_modules(cli.__path__):
        importlib.import_module(f"icegallop.cli.{mod.name}")
    assert set(main.commands) == set(COMMANDS)
    for name, module in COMMANDS.items():
        assert main.commands[name].callback.__module__ == f"icegallop.cli.{module}"
    code = ("import sys, json; from icegallop.cli import main\n"
            "try:\n    main(['modes', 'benchmark', '--json', '--quiet'])\n"
            "except SystemExit:\n    pass\n"
            "heavy = ['icegallop.analysis.timedomain', 'xarray', 'pandas', 'scipy.optimize',"
            " 'icegallop.app', 'matplotlib']\n"
            "print(json.dumps([m for m in heavy if m in sys.modules]), file=sys.stderr)\n")
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True, env={**os.environ, "OPENBLAS_NUM_THREADS": "1"})
    assert json.loads(res.stdout)["modes"], "modes printed no JSON"
    assert json.loads(res.stderr.strip().splitlines()[-1]) == []
