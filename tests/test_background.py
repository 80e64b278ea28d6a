"""``compare.background``: calls shared by one worker process and this one; same values either way.

The calls are stdlib functions, which the spawned worker imports by name whatever the test
runner's import mode.
"""

import math
import operator
import os
import time

import pytest

from compare.background import Background


@pytest.fixture(params=["fork", "interpreter"])
def start(request, monkeypatch):
    """Both ways of starting the worker: a fork (numba's threads not started) or a new interpreter."""
    import compare.background as background

    monkeypatch.setattr(background, "_numba_threads_started", lambda: request.param == "interpreter")
    return request.param


def test_values_in_order_and_where_they_ran(start):
    with Background() as bg:
        if not bg.in_worker:
            pytest.skip("one usable core: no worker")
        pid = bg.submit(os.getpid, here=False)
        a = bg.submit(pow, 2, 10)
        b = bg.submit(operator.add, a, 5, here=False)  # a Job argument stands for its value
        c = bg.submit(math.sqrt, 16.0, then=lambda v: v + 0.5)  # then: applied here
    assert pid.result() != os.getpid() and not pid.ran_here
    assert (a.result(), b.result(), c.result()) == (1024, 1029, 4.5)
    assert pid.seconds >= 0 and pid.cpu_seconds >= 0


def test_this_process_takes_what_the_worker_has_not_started():
    with Background() as bg:
        if not bg.in_worker:
            pytest.skip("one usable core: no worker")
        busy = bg.submit(time.sleep, 0.5, here=False)  # the worker is held up
        mine = [bg.submit(os.getpid) for _ in range(3)]
    assert busy.result() is None and not busy.ran_here
    assert all(j.ran_here and j.result() == os.getpid() for j in mine)


def test_this_process_takes_from_the_back_of_the_workers_backlog():
    with Background() as bg:
        if not bg.in_worker:
            pytest.skip("one usable core: no worker")
        bg.submit(time.sleep, 0.5, here=False)
        time.sleep(0.2)  # the worker has taken the sleep
        figs = [bg.submit(os.getpid, here=False) for _ in range(3)]
    # While two or more wait, this process takes the last; the worker takes the first after its sleep.
    assert [j.ran_here for j in figs] == [False, True, True]
    assert figs[0].result() != os.getpid() == figs[1].result() == figs[2].result()


def test_disabled_runs_at_once_here_and_raises_at_once():
    bg = Background(enabled=False)
    j = bg.submit(os.getpid, here=False)
    assert not bg.in_worker and j.ran_here and j.result() == os.getpid()
    with pytest.raises(ValueError, match="math domain error"):
        bg.submit(math.sqrt, -1.0)
    bg.close()


def test_a_failure_in_the_worker_is_raised_at_close_with_its_traceback(start):
    bg = Background()
    if not bg.in_worker:
        pytest.skip("one usable core: no worker")
    proc = bg._proc
    bg.submit(math.sqrt, -1.0, here=False)
    with pytest.raises(ValueError, match="math domain error") as info:
        bg.close()
    assert any("in the background process" in n for n in info.value.__notes__)
    assert proc.poll() is not None


def test_an_argument_that_does_not_pickle_fails_its_call_only():
    with pytest.raises(Exception, match="pickle|lambda"):
        with Background() as bg:
            if not bg.in_worker:
                pytest.skip("one usable core: no worker")
            bg.submit(operator.add, lambda: 0, 1, here=False)
            assert bg.submit(pow, 3, 2, here=False).result() == 9  # the worker goes on


def test_an_exception_here_stops_the_worker_without_waiting(start):
    t0 = time.perf_counter()
    with pytest.raises(KeyboardInterrupt):
        with Background() as bg:
            if not bg.in_worker:
                pytest.skip("one usable core: no worker")
            proc = bg._proc
            bg.submit(time.sleep, 30, here=False)
            raise KeyboardInterrupt
    assert time.perf_counter() - t0 < 10 and proc.poll() is not None


def test_numba_threads_are_restored():
    import numba

    n = numba.get_num_threads()
    with Background() as bg:
        if bg.in_worker:
            assert numba.get_num_threads() == 1
    assert numba.get_num_threads() == n


def test_a_script_without_a_main_guard_runs_once(tmp_path):
    """The worker is a fresh interpreter that imports this package only: the caller's script is
    not run again in it (multiprocessing's spawn would)."""
    import subprocess
    import sys

    script = tmp_path / "unguarded.py"
    script.write_text("import os\nfrom compare.background import Background\nprint('top')\n"
                      "with Background() as bg:\n"
                      "    print(bg.in_worker, bg.submit(os.getpid, here=False).result() != os.getpid())\n")
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(p or os.getcwd() for p in sys.path))
    r = subprocess.run([sys.executable, str(script)], capture_output=True, text=True, env=env, timeout=120)
    assert r.returncode == 0, r.stderr
    from compare.background import _usable_cores

    expect = "top\nTrue True\n" if _usable_cores() > 1 else "top\nFalse False\n"
    assert r.stdout == expect and r.stderr == ""
