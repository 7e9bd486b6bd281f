"""The native library: a simulation process never imports numba, arguments the compiled code
could misread are refused, a damaged cache file is rebuilt (not mapped: LLVM would crash),
a kernel that would allocate or call Python is refused at build time."""

import os
import subprocess
import sys
import textwrap

import numpy as np
import pytest

from ffstwin.sim.native import build, entries
from ffstwin.sim.native import loader as native_library


def _python(code: str, **env) -> str:
    out = subprocess.run(
        [sys.executable, "-c", textwrap.dedent(code)],
        capture_output=True,
        text=True,
        timeout=300,
        env={**os.environ, **env},
    )
    assert out.returncode == 0, out.stderr
    return out.stdout


def test_a_simulation_process_never_imports_numba():
    # the README example, a native run with its log, the recorded flows: all from the
    # cached object, so the process start stays short (numba's own start is ~0.5 s)
    native_library.library()  # built (if need be) by this process, as `make setup` does
    out = _python(
        """
        import sys
        import numpy as np
        from ffstwin.sim import Simulation, StateLog
        from ffstwin.sim.actuators.hydraulic import EhvActuatorParams, valve_flows
        from ffstwin.sim.runner import run_steps
        from ffstwin.sim.scenarios.part_a import build_rig_model
        spec, model = build_rig_model()
        with Simulation(model, {"cylinder": EhvActuatorParams()}, keyframe="mid_stroke") as sim:
            sim.step(10)
            run_steps(sim, np.full((50, 1), 0.05))
        row = EhvActuatorParams().packed(1e-4)
        valve_flows(np.zeros(3), np.full(3, 1e7), np.full(3, 1e7), row)
        print(sorted(m for m in sys.modules if m.split(".")[0] in ("numba", "scipy")))
        """
    )
    assert out.strip() == "[]"


def test_pack_refuses_what_the_compiled_code_could_misread():
    entry = entries.ENTRIES["valve_flows"]
    x = np.zeros(4)
    row = np.zeros(8)
    argv, _ = entries.pack(entry, (x, x, x, row, np.zeros(4), np.zeros(4)))
    assert argv[0] == x.ctypes.data and argv[1] == 4  # address, then shape
    ints = np.zeros(4, dtype=np.int64)
    argv, keep = entries.pack(entry, (ints, x, x, row, np.zeros(4), np.zeros(4)))
    assert keep[0].dtype == np.float64  # a read-only input is converted
    with pytest.raises(TypeError, match="'flow_a' must be a 1-D float64 array, got float32"):
        entries.pack(entry, (x, x, x, row, np.zeros(4, np.float32), np.zeros(4)))
    frozen = np.zeros(4)
    frozen.flags.writeable = False
    with pytest.raises(TypeError, match="'flow_b' must be writeable"):
        entries.pack(entry, (x, x, x, row, np.zeros(4), frozen))
    with pytest.raises(TypeError, match="'flow_a' must be C-contiguous"):
        entries.pack(entry, (x, x, x, row, np.zeros(8)[::2], np.zeros(4)))
    with pytest.raises(TypeError, match="'spool_position' must be a 1-D"):
        entries.pack(entry, (np.zeros((2, 2)), x, x, row, np.zeros(4), np.zeros(4)))
    with pytest.raises(TypeError, match="5 arguments for 6"):
        entries.pack(entry, (x, x, x, row, np.zeros(4)))


def test_a_strided_view_travels_with_its_step():
    # MuJoCo's warning counters are a strided view (struct of two ints): address, n, step
    entry = entries.ENTRIES["run_inputs"]
    warnings = np.zeros((8, 2), dtype=np.int32)[:, 1]
    values = (
        np.zeros(2, np.int64), 0, 0, np.zeros(1), np.zeros(1, np.int64), np.zeros((1, 1)),
        np.zeros(1), np.zeros(0, np.int64), warnings, np.zeros(0, np.int64), np.zeros((1, 3)), 0,
    )  # fmt: skip
    argv, _ = entries.pack(entry, values)
    i = 2 + 1 + 1 + 2 + 2 + 3 + 2 + 2  # slots before `warnings`
    assert tuple(argv[i : i + 3]) == (warnings.ctypes.data, 8, 2)


def test_the_valve_flow_entry_gives_the_orifice_law():
    # hand calculation: spool at +x, p_A = p_B = P_S/2 -> Q_A = K_q w sqrt(x^2 + c^2) dp / (dp^2
    # + p_cr^2)^(1/4) - K_q w c (same dp), with dp = P_S/2 - P_R on both orifices
    from ffstwin.sim.actuators.hydraulic import PARAM, EhvActuatorParams, valve_flows

    row = EhvActuatorParams().packed(1e-4)
    ps, pr = row[PARAM["supply_pressure"]], row[PARAM["return_pressure"]]
    names = ("flow_coefficient", "port_width", "radial_clearance", "transition_pressure")
    kq, w, c, pcr = (row[PARAM[k]] for k in names)
    x = 1e-4
    qa, qb = valve_flows(np.array([x]), np.array([ps / 2]), np.array([ps / 2]), row)
    dp_in, dp_out = ps - ps / 2, ps / 2 - pr
    law = lambda area, dp: kq * area * dp / (dp * dp + pcr * pcr) ** 0.25  # noqa: E731
    expected = law(w * np.hypot(x, c), dp_in) - law(w * c, dp_out)
    assert qa[0] == pytest.approx(expected, rel=1e-12)  # the same formula: rounding only
    assert qb[0] == pytest.approx(law(w * np.hypot(x, c), dp_out) - law(w * c, dp_in), rel=1e-12)


def test_the_symbol_check_refuses_allocation_and_python():
    import llvmlite.binding as llvm

    allocating = llvm.parse_assembly(
        """
        declare ptr @NRT_MemInfo_alloc_aligned(i64, i32)
        declare double @exp(double)
        define ptr @f(i64 %n) {
          %p = call ptr @NRT_MemInfo_alloc_aligned(i64 %n, i32 32)
          ret ptr %p
        }
        """
    )
    with pytest.raises(build.BuildError, match="would call NRT_MemInfo_alloc_aligned"):
        build.check_symbols(allocating)
    clean = llvm.parse_assembly(
        "declare double @exp(double)\n"
        "define double @f(double %x) {\n  %y = call double @exp(double %x)\n  ret double %y\n}\n"
    )
    build.check_symbols(clean)


def test_a_damaged_cache_file_is_refused_before_llvm_sees_it():
    obj = b"\x7fELF" + bytes(100)
    sealed = build.seal(obj)
    assert build.unseal(sealed) == obj
    with pytest.raises(ValueError, match="not an ffstwin native object"):
        build.unseal(b"garbage")
    with pytest.raises(ValueError, match="checksum"):
        build.unseal(sealed[:-10])


@pytest.mark.slow
def test_a_damaged_cache_file_is_rebuilt(tmp_path):
    # the process's own object copied into an empty cache (one build less: 40 s), damaged,
    # loaded again: rebuilt, and it steps
    code = """
        from ffstwin.sim.native import library
        print(library().path)
        """
    good = native_library.library().path
    path = tmp_path / "native" / good.name
    path.parent.mkdir()
    data = good.read_bytes()
    path.write_bytes(data[: len(data) // 2])
    path = str(path)
    again = _python(
        code
        + """
        from ffstwin.sim import Simulation
        from ffstwin.sim.actuators.hydraulic import EhvActuatorParams
        from ffstwin.sim.scenarios.part_a import build_rig_model
        spec, model = build_rig_model()
        with Simulation(model, {"cylinder": EhvActuatorParams()}, keyframe="mid_stroke") as s:
            s.step(100)
        """,
        FFSTWIN_CACHE_DIR=str(tmp_path),
    )
    assert again.strip() == path
    assert open(path, "rb").read() != data[: len(data) // 2]


def test_the_library_is_the_processs_one():
    assert native_library.library() is native_library.library()
    assert native_library.library().path.name == f"ffstwin-native-{native_library.key()}.o"
