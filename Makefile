# ffstwin: `make demo` runs the composed twin on the default scenario, `make test` the tests, `make lint` ruff (lint
# and format check), `make bench` the benchmarks, `make coverage` / `make mutation` the tests' own
# measures (branch coverage per subpackage; mutmut's killed and surviving mutants), `make lock` the
# lock re-resolved (requirements.lock: every install takes exactly its versions).
# Each target creates .venv if missing and installs the package with its dependencies; run as
# root on Debian, it also installs the system libraries headless (EGL) rendering needs.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.ffstwin-installed
OUT    ?= out

.PHONY: demo test test-fast lint bench coverage mutation setup lock clean

setup: $(STAMP)

$(STAMP): pyproject.toml requirements.lock
	@bash tools/install-system-deps.sh
	@test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --disable-pip-version-check -c requirements.lock -e '.[test]'
	$(BIN)/python -m ffstwin.sim.native
	@touch $(STAMP)

demo: $(STAMP)
	$(BIN)/ffstwin run --out $(OUT)/demo

test: $(STAMP)
	$(BIN)/python -m pytest

test-fast: $(STAMP)
	$(BIN)/python -m pytest -m "not slow"

coverage: $(STAMP)
	$(BIN)/python -m coverage run -m pytest
	$(BIN)/python tools/coverage_summary.py --json $(OUT)/coverage.json

mutation: $(STAMP)
	$(BIN)/python -m pip install --quiet --disable-pip-version-check -c requirements.lock -e '.[test,mutation]'
	$(BIN)/python tools/mutation.py --out $(OUT)/mutation

lint: $(STAMP)
	$(BIN)/ruff check src tests bench tools
	$(BIN)/ruff format --check src tests bench tools

bench: $(STAMP)
	$(BIN)/python bench/bench_rig.py --json $(OUT)/bench/rig.json
	$(BIN)/python bench/bench_motion_base.py --json $(OUT)/bench/motion_base.json
	$(BIN)/python bench/bench_electric.py --json $(OUT)/bench/electric.json
	$(BIN)/python bench/bench_column.py --json $(OUT)/bench/column.json
	$(BIN)/python bench/bench_twin.py --json $(OUT)/bench/twin.json
	$(BIN)/python bench/bench_host.py --json $(OUT)/bench/host.json
	$(BIN)/python bench/bench_live.py --json $(OUT)/bench/live.json
	$(BIN)/python bench/bench_sweep.py --json $(OUT)/bench/sweep.json
	$(BIN)/python bench/bench_video.py --json $(OUT)/bench/video.json

lock:
	PYTHON=$(PYTHON) bash tools/lock.sh

clean:
	rm -rf $(OUT) .pytest_cache
