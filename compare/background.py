"""Work that no later step reads, shared between this process and one worker process.

``sandpile reproduce`` spends a third of its CPU time drawing figures and a fifth in the
continuum convergence studies, and no section reads what they produce. :class:`Background`
queues such calls; one worker process (:func:`_start_worker`) takes them one at a time, in order, while the main
process goes on with the lattice sections, and when the main process is done with its own work
(:meth:`Background.close`) it takes what the worker has not started yet. So on two cores the
two overlap and finish together, whatever the split of the work.

A call is a module-level function with picklable arguments (arrays, bases, ridge sets: a few
hundred kB per figure). Where it runs changes when it is done, never what it computes: each
call depends on its arguments only (and seeds its own randomness, if any). With one usable
core, or ``enabled=False``, every call runs at once, in this process.

While the worker lives both processes run numba kernels on one thread each (a parallel
kernel's second thread would only wait for a core the other process holds). The worker ignores
Ctrl-C: the main process takes it, and an exception there stops the worker
(:meth:`Background.terminate`), so nothing is written into an output folder after it is abandoned.
"""

from __future__ import annotations

import collections
import os
import pickle
import signal
import threading
import time
import traceback

__all__ = ["Background", "Job"]


def _timed(fn, args, kw):
    """``fn(*args, **kw)`` with its wall and CPU seconds (of the process that runs it)."""
    t0, c0 = time.perf_counter(), time.process_time()
    value = fn(*args, **kw)
    return value, time.perf_counter() - t0, time.process_time() - c0


def _one_thread() -> int:
    """Numba kernels on one thread; returns the number they had."""
    import numba

    n = numba.get_num_threads()
    numba.set_num_threads(1)
    return n


class _Channel:
    """Whole pickled objects over a pair of pipes (a pickle stream delimits itself)."""

    def __init__(self, read_fd: int, write_fd: int):
        self._r, self._w = os.fdopen(read_fd, "rb"), os.fdopen(write_fd, "wb")

    def send(self, obj) -> None:
        data = pickle.dumps(obj, protocol=pickle.HIGHEST_PROTOCOL)  # whole, so a failure writes nothing
        self._w.write(data)
        self._w.flush()

    def recv(self):
        return pickle.load(self._r)

    def close(self) -> None:
        for f in (self._w, self._r):
            try:
                f.close()
            except OSError:
                pass


def _serve(read_fd: int, write_fd: int) -> None:
    """The worker: run each ``(fn, args, kw)`` received, send back ``("ok", (value, wall, cpu))``
    or ``("error", exception)``; stop at ``None`` or when the main process is gone."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    _one_thread()
    conn = _Channel(read_fd, write_fd)
    while True:
        try:
            task = conn.recv()
        except (EOFError, OSError):
            return
        if task is None:
            return
        try:
            reply = ("ok", _timed(*task))
        except BaseException as exc:  # noqa: BLE001 - every failure goes back to the caller
            exc.add_note("in the background process:\n" + traceback.format_exc())
            try:
                pickle.dumps(exc)
            except Exception:
                exc = RuntimeError(f"{type(exc).__name__}: {exc}\n" + "\n".join(exc.__notes__))
            reply = ("error", exc)
        try:
            conn.send(reply)
        except Exception as exc:  # noqa: BLE001 - a value that does not pickle
            conn.send(("error", RuntimeError(f"the background call's value does not pickle: {exc}")))


class _Forked:
    """The ``poll`` / ``kill`` / ``wait`` of :class:`subprocess.Popen` for a forked child."""

    def __init__(self, pid: int):
        self.pid, self.returncode = pid, None

    def poll(self):
        if self.returncode is None:
            pid, status = os.waitpid(self.pid, os.WNOHANG)
            if pid:
                self.returncode = os.waitstatus_to_exitcode(status)
        return self.returncode

    def kill(self) -> None:
        if self.poll() is None:
            os.kill(self.pid, signal.SIGKILL)

    def wait(self):
        if self.returncode is None:
            self.returncode = os.waitstatus_to_exitcode(os.waitpid(self.pid, 0)[1])
        return self.returncode


def _numba_threads_started() -> bool:
    import numba

    try:
        numba.threading_layer()  # raises until a parallel kernel has started the layer's threads
    except ValueError:
        return False
    return True


def _start_worker():
    """The worker process on two pipes, running :func:`_serve`; returns ``(process, channel)``.

    A fork while numba's threading layer has not started and no other Python thread runs (the
    command line: nothing has run yet), so the worker shares this process's imports instead of importing them again (0.7 s of
    CPU); else a new ``python -c`` interpreter, since a forked child would inherit a thread pool
    half-initialised. Either way the caller's ``__main__`` script is not run again (as
    multiprocessing's spawn would), and the worker has a session of its own: a Ctrl-C on the
    terminal reaches this process only, which then stops the worker.
    """
    import sys

    task_r, task_w = os.pipe()
    reply_r, reply_w = os.pipe()
    import threading

    # Other Python threads could hold a lock at the fork that the child would then wait for.
    if sys.platform.startswith("linux") and threading.active_count() == 1 and not _numba_threads_started():
        pid = os.fork()
        if pid == 0:  # the child: serve, then leave without the parent's exit handlers
            code = 1
            try:
                os.setsid()
                os.close(task_w)
                os.close(reply_r)
                _serve(task_r, reply_w)
                code = 0
            finally:
                os._exit(code)
        proc = _Forked(pid)
    else:
        import subprocess

        # The child imports this package from where this process did.
        env = dict(os.environ, PYTHONPATH=os.pathsep.join(p or os.getcwd() for p in sys.path))
        code = f"from compare.background import _serve; _serve({task_r}, {reply_w})"
        proc = subprocess.Popen([sys.executable, "-c", code], pass_fds=(task_r, reply_w), env=env,
                                stdin=subprocess.DEVNULL, start_new_session=True)
    os.close(task_r)
    os.close(reply_w)
    return proc, _Channel(reply_r, task_w)


class Job:
    """One call of :meth:`Background.submit`: its value, and the seconds it took where it ran."""

    def __init__(self, fn, args, kw, then=None, here=True):
        self._task, self._then, self.here = (fn, args, kw), then, here
        self._done = threading.Event()
        self._reply = None
        self.seconds = self.cpu_seconds = 0.0
        self.ran_here = False

    @property
    def ready(self) -> bool:
        """Every Job among its arguments is done."""
        return all(a._done.is_set() for a in self._task[1] if isinstance(a, Job))

    def _resolved(self):
        """The task with each Job argument replaced by its value."""
        fn, args, kw = self._task
        return fn, tuple(a.result() if isinstance(a, Job) else a for a in args), kw

    def _finish(self, status, payload) -> None:
        if status == "ok":
            value, self.seconds, self.cpu_seconds = payload
            try:
                payload = value if self._then is None else self._then(value)
            except Exception as exc:  # noqa: BLE001 - raised again by result()
                status, payload = "error", exc
        self._reply = (status, payload)
        self._done.set()

    def _run_here(self) -> None:
        self.ran_here = True
        try:
            payload = _timed(*self._resolved())
        except BaseException as exc:  # noqa: BLE001 - raised again by result()
            self._finish("error", exc)
            if not isinstance(exc, Exception):
                raise
            return
        self._finish("ok", payload)

    def result(self):
        """Wait for the call; its value (after ``then``), or its exception raised here."""
        self._done.wait()
        status, payload = self._reply
        if status == "error":
            raise payload
        return payload


def _usable_cores() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not Linux
        return os.cpu_count() or 1


class Background:
    """A queue of calls shared by one worker process and, at :meth:`close`, this process.

    Parameters
    ----------
    enabled : bool
        False, or a machine with one usable core: every call runs at once, here.

    Use as a context manager: a clean exit runs or waits for every call (re-raising the first
    failure); an exception terminates the worker without waiting.
    """

    def __init__(self, enabled: bool = True):
        #: The label of the calls submitted now (``reproduce`` sets it to the running section).
        self.section = ""
        self.jobs: list[tuple[str, Job]] = []
        self._queue: collections.deque = collections.deque()
        self._cond = threading.Condition()
        self._closing = False
        self._proc = None
        if enabled and _usable_cores() > 1:
            self._proc, self._conn = _start_worker()
            self._threads = _one_thread()
            self._dispatcher = threading.Thread(target=self._dispatch, daemon=True, name="sandpile-dispatch")
            self._dispatcher.start()

    @property
    def in_worker(self) -> bool:
        """True while a worker process takes calls."""
        return self._proc is not None

    def submit(self, fn, *args, then=None, here: bool = True, **kw) -> Job:
        """Queue ``fn(*args, **kw)``; its seconds are counted to :attr:`section`.

        A :class:`Job` among ``args`` stands for its value: the call waits until it is done.
        ``here=False``: a call for the worker (e.g. a figure: the worker has matplotlib loaded,
        this process has not), which it takes before the others, so that those this process may
        take are left for it; this process takes one only at :meth:`close`, from the back of a
        backlog of two or more. ``then``: applied to the value in this
        process (e.g. merging it with what this process computed); never sent to the worker.
        """
        job = Job(fn, args, kw, then, here)
        self.jobs.append((self.section, job))
        if self._proc is None:
            job._run_here()
            if job._reply[0] == "error":  # here, a failure stops the job at once
                self.jobs.pop()
                job.result()
        else:
            with self._cond:
                self._queue.append(job)
                self._cond.notify_all()
        return job

    def _take(self, wait: bool, here: bool, prefer=()):
        """The next ready call for the worker (``here=False``) or for this process (``prefer``:
        those of these calls first)."""
        with self._cond:
            while True:
                ready = [j for j in self._queue if j.ready and (j.here or not here)]
                if here:
                    job = next((j for j in ready if j in prefer), ready[0] if ready else None)
                else:  # the worker: the calls only it may run first
                    job = next((j for j in ready if not j.here), ready[0] if ready else None)
                if job is not None:
                    self._queue.remove(job)
                    return job
                if not wait or self._closing:
                    return None
                self._cond.wait()

    def _dispatch(self) -> None:
        """Feed the worker one call at a time (pickling happens here, off the main thread)."""
        while (job := self._take(wait=True, here=False)) is not None:
            try:
                self._conn.send(job._resolved())
            except Exception as exc:  # noqa: BLE001 - an argument that does not pickle
                job._finish("error", exc)
                self._notify()
                continue
            try:
                job._finish(*self._conn.recv())
                self._notify()
            except (EOFError, OSError, ValueError, pickle.UnpicklingError):
                job._finish("error", RuntimeError(
                    f"the background process ended unexpectedly (exit code {self._proc.poll()})"))
                return  # the worker is gone (terminated, or killed from outside)
        try:
            self._conn.send(None)
        except OSError:
            pass

    def _notify(self) -> None:
        with self._cond:  # a finished call may make another one ready
            self._cond.notify_all()

    def seconds(self, key: str) -> tuple[float, float]:
        """Wall and CPU seconds of the finished calls labelled ``key`` that the worker ran (those run
        here are in this process's own time)."""
        done = [j for k, j in self.jobs if k == key and not j.ran_here]
        return sum(j.seconds for j in done), sum(j.cpu_seconds for j in done)

    def wait(self, jobs) -> list:
        """The values of ``jobs``; meanwhile this process takes the queued calls it may run
        (those of ``jobs`` first)."""
        jobs = list(jobs)
        for job in jobs:
            while not job._done.is_set() and (mine := self._take(wait=False, here=True, prefer=jobs)) is not None:
                mine._run_here()
                self._notify()
        return [job.result() for job in jobs]

    def _take_backlog(self):
        """A call from the back of the worker's queue while two or more wait there (the worker
        will not reach the last of them soon; a first figure here costs the matplotlib import)."""
        with self._cond:
            ready = [j for j in self._queue if j.ready]
            if len(ready) < 2:
                return None
            self._queue.remove(ready[-1])
            return ready[-1]

    def close(self) -> None:
        """Run here what the worker has not started (all the calls this process may take, and
        the worker's backlog), wait for the rest (raising the first failure)."""
        try:
            while (job := self._take(wait=False, here=True) or self._take_backlog()) is not None:
                job._run_here()
                self._notify()
            self.wait(job for _, job in self.jobs)
        except BaseException:
            self.terminate()
            raise
        self._stop(join=True)

    def terminate(self) -> None:
        """Stop the worker now, whatever it is doing."""
        if self._proc is not None:
            self._proc.kill()
        self._stop(join=False)

    def _stop(self, join: bool) -> None:
        with self._cond:
            self._closing = True
            self._queue.clear()
            self._cond.notify_all()
        if self._proc is None:
            return
        import numba

        if join:
            self._dispatcher.join()
            # Every call is answered and the worker idles: its interpreter's teardown (0.4 s with
            # numba and matplotlib loaded) would only delay the end.
            self._proc.kill()
        self._proc.wait()
        self._conn.close()
        numba.set_num_threads(self._threads)
        self._proc = None

    def __enter__(self):
        return self

    def __exit__(self, exc_type, exc, tb):
        if exc_type is None:
            self.close()
        else:
            self.terminate()
        return False
