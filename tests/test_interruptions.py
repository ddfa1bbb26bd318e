"""Issue 30: an interrupted command says so in one line and leaves no process behind.

Each test runs real processes: the long commands are started, interrupted mid-computation, and their exit
status and last line read; a worker pool's parent is killed and its workers' end awaited.
"""

import os
import signal
import subprocess
import sys
import textwrap
import time

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

LONG_COMMANDS = {  # each runs well past the wait below on two cores, also beside the others
    "bound": ["bound", "--duration", "60", "--window", "5", "60", "--road", "C", "--seed", "7"],
    "report": ["report", "--quick", "--out", "{tmp}/report"],
    "benchmark": ["benchmark", "--out", "{tmp}/bench", "--no-train", "--policy", "agents/policies/rl",
                  "--workers", "2"],
    "train": ["train", "--algo", "ppo", "--timesteps", "300000", "--n-envs", "8", "--out", "{tmp}/train"],
    "uq": ["uq", "--method", "mcs", "--samples", "4000", "--uncertain", "k1,k3", "--controller", "lqg",
           "--duration", "50"],
}


def _alive(pid: int) -> bool:
    """Whether ``pid`` runs (a zombie, exited but not yet reaped, counts as gone)."""
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().split(")")[-1].split()[0] != "Z"
    except OSError:
        return False


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc and sends POSIX signals")
def test_ctrl_c_during_a_long_command_exits_130_with_one_line(tmp_path):
    """SIGINT during ``bound``, ``report``, ``benchmark``, ``train`` and ``uq`` (all five at once, each well into
    its work) ends each with exit status 130 and the one line ``ridegym: interrupted``, in seconds. Before
    issue 30, ``bound`` ended with a numba SystemError (exit 1) and ``benchmark`` waited for its workers."""
    procs = {}
    for name, args in LONG_COMMANDS.items():
        cmd = [sys.executable, "-m", "ridegym.apps.cli"] + [a.format(tmp=tmp_path) for a in args]
        procs[name] = subprocess.Popen(cmd, cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    time.sleep(40.0)  # five starts on two cores: their imports alone took 30 s on one machine (torch, scipy 1.17)
    for p in procs.values():
        p.send_signal(signal.SIGINT)
    t0 = time.perf_counter()
    for name, p in procs.items():
        _, err = p.communicate(timeout=60)
        lines = err.strip().splitlines()
        assert p.returncode == 130, (name, p.returncode, lines[-40:])  # a crash: the fault handler's stack
        assert lines[-1] == "ridegym: interrupted", (name, lines[-5:])
        assert not any("Traceback" in x or "internal error" in x for x in lines), (name, lines)
    assert time.perf_counter() - t0 < 15.0


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc and sends POSIX signals")
def test_a_killed_parents_pool_workers_end_within_seconds():
    """SIGKILL leaves a parent no time to stop its pool: the workers of :func:`uq.local_processes`, busy in a
    task, end by themselves within a few seconds (:func:`ridegym.threads.exit_with_parent`)."""
    script = textwrap.dedent("""
        import os, sys, time
        from uq import local_processes

        def busy(_):
            time.sleep(120)
            return os.getpid()

        if __name__ == "__main__":
            pool = local_processes(2)
            futures = [pool.submit(busy, i) for i in range(2)]
            time.sleep(3.0)  # the workers are up and busy
            print(" ".join(str(p.pid) for p in pool._processes.values()), flush=True)
            time.sleep(300)
    """)
    path = os.path.join(ROOT, ".pytest_cache", "killed_parent.py")
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "w") as f:
        f.write(script)
    parent = subprocess.Popen([sys.executable, path], cwd=ROOT, stdout=subprocess.PIPE, text=True)
    try:
        workers = [int(x) for x in parent.stdout.readline().split()]
        assert len(workers) == 2 and all(_alive(w) for w in workers)
        parent.send_signal(signal.SIGKILL)
        parent.wait(timeout=10)
        deadline = time.perf_counter() + 5.0
        while any(_alive(w) for w in workers) and time.perf_counter() < deadline:
            time.sleep(0.1)
        assert not any(_alive(w) for w in workers), "a pool worker outlived its killed parent by 5 s"
    finally:
        if parent.poll() is None:
            parent.kill()
        os.remove(path)
