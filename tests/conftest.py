import pathlib
import signal
import sys

import pytest

import ffstwin  # noqa: F401  (sets MUJOCO_GL for headless rendering before mujoco loads)

sys.path.insert(0, str(pathlib.Path(__file__).parent))

# every module that holds a compiled kernel (imported here so python_kernels can swap them all)
KERNEL_MODULES = (
    "ffstwin.sim.actuators.hydraulic.kernel",
    "ffstwin.controllers.pid_kernel",
    "ffstwin.controllers.jack_servo_kernel",
    "ffstwin.controllers.column_kernel",
    "ffstwin.controllers.motion_kernels",
    "ffstwin.washout.kernel",
    "ffstwin.sim.actuators.electric.kernel",
    "ffstwin.controllers.electric_servo_kernel",
)

# A shell that starts a background job without job control (``make test &`` in a script,
# ``nohup ... &``) starts it with SIGINT ignored, and Python then installs no handler of its
# own: the tests of Ctrl-C need Python's default, as an interactive run has it.
if signal.getsignal(signal.SIGINT) is signal.SIG_IGN:
    signal.signal(signal.SIGINT, signal.default_int_handler)


def swap_in_python_kernels(monkeypatch) -> int:
    """Replace every numba dispatcher in ffstwin's modules by its Python source (``py_func``)
    for one test: a Python caller then runs the whole kernel stack as Python, which is what
    coverage.py and mutation testing can see. Returns how many were swapped (0 when
    ``NUMBA_DISABLE_JIT=1``, where ``njit`` already returns the Python function)."""
    import importlib

    from numba.core.dispatcher import Dispatcher

    for name in KERNEL_MODULES:
        importlib.import_module(name)
    swapped = 0
    for name, module in list(sys.modules.items()):
        if not name.startswith("ffstwin.") or module is None:
            continue
        for attr, value in list(vars(module).items()):
            if isinstance(value, Dispatcher):
                monkeypatch.setattr(module, attr, value.py_func)
                swapped += 1
    return swapped


@pytest.fixture
def python_kernels(monkeypatch):
    """This test on the Python source of every compiled kernel (see swap_in_python_kernels)."""
    swap_in_python_kernels(monkeypatch)


@pytest.fixture(params=["compiled", "python"])
def kernel_mode(request, monkeypatch):
    """The test once on the compiled kernels and once on their Python source."""
    if request.param == "python":
        swap_in_python_kernels(monkeypatch)
    return request.param
