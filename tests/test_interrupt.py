"""Ctrl-C inside the command line's deferred interrupt: every thread stops, at once."""

import os
import signal
import threading
import time

import pytest

from icegallop import interrupt


def _press_ctrl_c():
    os.kill(os.getpid(), signal.SIGINT)
    time.sleep(0.01)  # the Python-level handler runs at the next bytecode


def test_one_ctrl_c_stops_every_thread_that_checks():
    # the flag is not consumed by the first check: the benchmark's time-domain thread and
    # its main thread both stop
    seen = []

    def worker():
        try:
            interrupt.check()
        except KeyboardInterrupt:
            seen.append("worker")

    with pytest.raises(KeyboardInterrupt), interrupt.deferred_interrupt():
        _press_ctrl_c()
        assert interrupt.requested()
        th = threading.Thread(target=worker)
        th.start()
        th.join()
        assert seen == ["worker"]
        interrupt.check()
    assert not interrupt.requested()  # undone when the context is left
    interrupt.check()  # and outside the context nothing is raised


def test_a_main_thread_that_never_checks_is_interrupted_after_the_grace():
    # a loop without check() (numba compiling on a first run, a long solve): the
    # interruption is raised in it anyway, GRACE seconds after Ctrl-C
    with pytest.raises(KeyboardInterrupt), interrupt.deferred_interrupt():
        _press_ctrl_c()
        t0 = time.perf_counter()
        while time.perf_counter() - t0 < 5.0:
            sum(range(1000))  # busy, never checking
    assert time.perf_counter() - t0 < interrupt.GRACE + 0.5


def test_what_is_kept_is_recorded_for_the_closing_line():
    with pytest.raises(KeyboardInterrupt), interrupt.deferred_interrupt():
        interrupt.kept("3 of 11 cases in sweep/cases")
        interrupt.kept("3 of 11 cases in sweep/cases")  # once
        _press_ctrl_c()
        interrupt.check()
    assert interrupt.kept_list() == ["3 of 11 cases in sweep/cases"]


def test_a_command_stuck_in_c_code_is_ended_by_the_watchdog(tmp_path):
    # the main thread inside one long BLAS call (as inside LLVM compiling the kernels on a
    # first run): neither check() nor the raised interruption can reach it; the watchdog
    # ends the command HARD_STOP seconds after Ctrl-C, with the usual one line
    import subprocess
    import sys

    script = tmp_path / "stuck.py"
    script.write_text(
        "import numpy as np\n"
        "from icegallop.cli.common import handle_errors\n"
        "a = np.random.default_rng(0).random((5000, 5000))\n"
        "@handle_errors\n"
        "def run():\n"
        "    print('started', flush=True)\n"
        "    a @ a  # one matrix product: tens of seconds in BLAS, the GIL released\n"
        "run()\n")
    env = {**os.environ, "OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1"}
    proc = subprocess.Popen([sys.executable, str(script)], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, env=env)
    assert proc.stdout.readline().strip() == "started"
    time.sleep(0.5)
    t0 = time.time()
    proc.send_signal(signal.SIGINT)
    _out, err = proc.communicate(timeout=60)
    took = time.time() - t0
    assert proc.returncode == 130, err
    assert err.strip().splitlines() == ["icegallop: error: interrupted (nothing unfinished "
                                        "was written)"], err
    assert interrupt.HARD_STOP - 0.2 < took < interrupt.HARD_STOP + 1.0, took


def test_a_worker_ends_itself_when_its_parent_is_killed():
    # a study killed outright (SIGKILL: no handler runs, its workers are not stopped)
    # must not leave its workers computing: each ends within its poll (1 s) of the parent
    import subprocess
    import sys

    code = ("import os, sys, time\n"
            "from icegallop.study.pool import worker_pool\n"
            "with worker_pool(1) as pool:\n"
            "    print(pool.submit(os.getpid).result(), flush=True)\n"
            "    pool.submit(time.sleep, 120)\n"
            "    time.sleep(120)\n")
    parent = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True)
    try:
        worker = int(parent.stdout.readline())
        os.kill(worker, 0)  # running
        parent.kill()
        parent.wait(10)
        end = time.monotonic() + 10.0  # the poll, and a loaded machine's scheduling
        while time.monotonic() < end:
            try:
                os.kill(worker, 0)
            except ProcessLookupError:
                break
            time.sleep(0.1)
        else:
            os.kill(worker, signal.SIGKILL)
            pytest.fail("the worker outlived its killed parent by 10 s")
    finally:
        parent.kill()
