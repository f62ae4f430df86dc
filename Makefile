# aerokit: two commands on a fresh machine -- `make demo` and `make test`.
#
# Every install takes the exact versions in requirements.lock (runtime, test and extra dependencies,
# pip and the build backend included); `make lock` regenerates it from pyproject.toml's lower bounds.
PYTHON ?= python3
VENV   ?= .venv
PY     := $(VENV)/bin/python
OUT    ?= out
LOCK   ?= requirements.lock
EXTRAS := test,dask,jsbsim
STAMP  := $(VENV)/.installed
# test processes (pytest-xdist; one test file per process so a file's module fixtures are solved once)
TEST_WORKERS ?= auto

.PHONY: demo test bench charts install lock check-lock clean

$(PY):
	$(PYTHON) -m venv $(VENV)

$(STAMP): $(PY) pyproject.toml $(LOCK) examples/aerokit-example-plugin/pyproject.toml
	$(PY) -m pip install --quiet -c $(LOCK) pip setuptools wheel
	$(PY) -m pip install --quiet -c $(LOCK) --build-constraint $(LOCK) -e ".[$(EXTRAS)]"
	$(PY) -m pip install --quiet -c $(LOCK) --build-constraint $(LOCK) --no-deps -e examples/aerokit-example-plugin
	$(PY) tests/lockfile.py check $(LOCK)
	@touch $(STAMP)

install: $(STAMP)

## the main job on the built-in vehicles: tables, plots, a small envelope and its report (in $(OUT)/)
demo: $(STAMP)
	$(PY) -m envelope.demo --out $(OUT)

## the whole test suite
test: $(STAMP)
	$(PY) -m pytest -q -n $(TEST_WORKERS) --dist loadfile

## the installed versions are exactly the locked ones (also run by every install and by the tests)
check-lock: $(STAMP)
	$(PY) tests/lockfile.py check $(LOCK)

## regenerate requirements.lock: the newest versions pyproject.toml admits, resolved in a fresh venv
lock:
	rm -rf $(VENV)-lock
	$(PYTHON) -m venv $(VENV)-lock
	$(VENV)-lock/bin/python -m pip install --quiet --upgrade pip setuptools wheel
	$(VENV)-lock/bin/python -m pip install --quiet -e ".[$(EXTRAS)]"
	$(VENV)-lock/bin/python tests/lockfile.py write $(LOCK)
	rm -rf $(VENV)-lock
	@echo "wrote $(LOCK); run 'rm -rf $(VENV) && make test' to install and test exactly these versions"

## speed figures (medians, ratios): see benchmarks/
bench: $(STAMP)
	@for b in benchmarks/bench_*.py; do echo "== $$b"; $(PY) $$b || exit 1; done

## every digitized chart beside its closed form, for a person to check
charts: $(STAMP)
	$(PY) -m aerokit_plugins.chart_overlay $(OUT)/charts

clean:
	rm -rf $(OUT) .pytest_cache .hypothesis
