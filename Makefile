# The two entry points of the README: `make demo` and `make test`.
# Both create .venv from a bare Python 3.11 (PYTHON=...) and install into it.

PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
PY := $(BIN)/python
STAMP := $(VENV)/.installed

.PHONY: demo test wheel-test lint typecheck pytest bench urdf figures api install core stubs clean

$(PY):
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip

# The build requirements go into .venv itself, so the compiled core is built against the
# pin that runs it, and `make core` rebuilds it in place after a C++ change.
BUILD_REQS := 'scikit-build-core>=0.12' 'nanobind>=2.4' 'cmeel-eigen>=3.4' 'cmeel-urdfdom-headers>=1.1' 'pin==4.1.0'
INSTALL := $(PY) -m pip install --quiet --no-build-isolation -e '.[test,can,plot]'

# Reinstall (and rebuild the core) when the dependencies or the C++ change.
$(STAMP): pyproject.toml CMakeLists.txt $(shell find src/core -type f 2>/dev/null) | $(PY)
	$(PY) -m pip install --quiet $(BUILD_REQS)
	$(INSTALL)
	touch $(STAMP)

core: | $(PY)
	$(INSTALL)
	touch $(STAMP)

install: $(STAMP)

demo: $(STAMP)
	$(BIN)/cukekin demo --figure build/demo.png

lint: $(STAMP)
	$(BIN)/ruff check src tests benchmarks docs
	$(BIN)/ruff format --check src tests benchmarks docs

typecheck: $(STAMP)
	$(BIN)/mypy --strict src tests

pytest: $(STAMP)
	$(BIN)/python -m pytest -q

test: lint typecheck pytest

# What users install: the sdist, the wheel built from it (the core compiled once more, in
# a build folder of its own) and a fresh venv running it (tests/test_wheel.py; .ci/run).
wheel-test: $(STAMP)
	CUKEKIN_WHEEL_TEST=1 $(BIN)/python -m pytest -q -s -p no:cacheprovider tests/test_wheel.py

# The benchmarks of benchmarks/, without asv building environments.
bench: $(STAMP)
	$(PY) benchmarks/run.py

# Regenerate the committed URDF and the docs' figures.
urdf: $(STAMP)
	$(BIN)/cukekin urdf --output urdf/cucumber_arm.urdf

figures: $(STAMP)
	$(PY) docs/make_figures.py

# Type stubs of the compiled extension modules (tests/test_stubs.py checks they are current).
CORE_MODULES := _col_core _ik_core _kin_core _pin_core
stubs: $(STAMP)
	for m in $(CORE_MODULES); do $(PY) -m nanobind.stubgen -q -m cukekin.$$m -o src/cukekin/$$m.pyi; done

api: $(STAMP)
	$(PY) docs/make_api.py

clean:
	rm -rf $(VENV) .mypy_cache .ruff_cache .pytest_cache .hypothesis build src/*.egg-info
