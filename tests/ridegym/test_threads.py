"""The thread policy's helpers (ridegym.threads); the bit-identity over threads is in test_simulation.py."""

from ridegym import threads


def test_a_cold_kernel_cache_is_announced_and_a_warm_one_is_not(tmp_path):
    """The first compile after an install takes a minute or two: ``compile_notice`` says so when numba's cache has no
    index for the kernel newer than its source, and stays silent when it has one."""
    import importlib.util
    import io
    import os
    import time

    src = tmp_path / "mod.py"
    src.write_text("def f(x):\n    return x\n")
    spec = importlib.util.spec_from_file_location("mod", src)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    out = io.StringIO()
    assert threads.compile_notice(mod.f, out) and "compiling" in out.getvalue()
    cache = tmp_path / "__pycache__"
    cache.mkdir(exist_ok=True)
    index = cache / "mod.f-1.py311.nbi"
    index.write_text("")
    later = time.time() + 10
    os.utime(index, (later, later))
    quiet = io.StringIO()
    assert not threads.compile_notice(mod.f, quiet) and quiet.getvalue() == ""


def test_the_compile_notice_comes_before_the_first_compiled_call(monkeypatch):
    """A process's first compiled call can be the step-size rule's Jacobian (Simulator.build), long before the
    first step: the notice is asked for there, once per process, so that a log never shows minutes of silence."""
    from ridegym import kernel, plant
    from ridegym.human import HumanParams
    from ridegym.seat import SeatParams
    from ridegym.vehicle import VehicleParams

    calls = []
    monkeypatch.setattr(threads, "_state", {})
    monkeypatch.setattr(threads, "compile_notice", lambda fn, stream=None: calls.append(fn) or False)
    real = kernel.state_jacobian
    monkeypatch.setattr(kernel, "state_jacobian", lambda *a: (calls.append("jacobian"), real(*a))[1])
    row = plant.pack_member(HumanParams(), SeatParams(), VehicleParams(), "passive")
    plant.coupled_jacobians(row, SeatParams(), "passive")
    plant.coupled_jacobians(row, SeatParams(), "passive")
    assert calls[0] is kernel.advance_serial and calls.count(kernel.advance_serial) == 1 and "jacobian" in calls
