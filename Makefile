# The two entry points of the README: `make demo` and `make test`.
# Both create .venv from a bare Python 3.11 (PYTHON=...) and install into it.

PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
PY := $(BIN)/python
STAMP := $(VENV)/.installed

.PHONY: demo test durations install-check install-check-build install-check-test sdist wheel wheels repair lint typecheck pytest simd-paths bench urdf figures browser api install core stubs clean asan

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

# The suite in $(PYTEST_SHARDS) processes at once (the tests dealt out by their cost in
# tests/durations.json, see tests/conftest.py), each shard's report printed when all are done.
PYTEST_SHARDS ?= 2
pytest: $(STAMP)
	@mkdir -p build; rc=0; pids=; \
	for i in $$(seq 0 $$(($(PYTEST_SHARDS) - 1))); do \
	  CUKEKIN_TEST_SHARD=$$i/$(PYTEST_SHARDS) $(BIN)/python -m pytest -q -p no:cacheprovider \
	    >build/pytest-$$i.log 2>&1 & pids="$$pids $$!"; \
	done; \
	for p in $$pids; do wait $$p || rc=1; done; \
	for i in $$(seq 0 $$(($(PYTEST_SHARDS) - 1))); do echo "== pytest shard $$i/$(PYTEST_SHARDS)"; \
	  if [ $$rc -eq 0 ]; then tail -n 12 build/pytest-$$i.log; else cat build/pytest-$$i.log; fi; \
	done; exit $$rc

# Measure each test's cost for the shards (tests/durations.json): the suite, sharded as
# `make pytest` runs it, each process writing what it measured to build/durations/.
durations: $(STAMP)
	rm -rf build/durations
	-CUKEKIN_TEST_DURATIONS=build/durations $(MAKE) --no-print-directory pytest
	$(PY) -c "import json, pathlib, sys; d = {}; [d.update(json.loads(p.read_text())) for p in pathlib.Path('build/durations').glob('*.json')]; pathlib.Path('tests/durations.json').write_text(json.dumps(dict(sorted(d.items())), indent=0) + chr(10))"

# The kernel tests once more under each SIMD path below the CPU's widest (CUKEKIN_SIMD,
# read at import): what an AVX2-only or an older computer runs is tested here too.
# Of tests/test_simd.py only the check of the path asked for: its other tests start
# interpreters with CUKEKIN_SIMD set themselves, and `make pytest` runs them.
SIMD_TESTS := tests/test_kin_core.py tests/test_analytic_ik.py tests/test_chain.py \
	tests/test_simd.py::test_every_module_runs_the_same_path_and_it_is_the_one_asked_for
simd-paths: $(STAMP)
	@mkdir -p build; rc=0; pids=; \
	for path in avx2 scalar; do \
	  CUKEKIN_SIMD=$$path $(BIN)/python -m pytest -q -p no:cacheprovider $(SIMD_TESTS) \
	    >build/simd-$$path.log 2>&1 & pids="$$pids $$!"; \
	done; \
	for p in $$pids; do wait $$p || rc=1; done; \
	for path in avx2 scalar; do echo "== CUKEKIN_SIMD=$$path"; \
	  if [ $$rc -eq 0 ]; then tail -n 3 build/simd-$$path.log; else cat build/simd-$$path.log; fi; \
	done; \
	exit $$rc

# ruff first (seconds); then mypy beside the pytest shards (it fills the core that the
# shard which ends first leaves idle), each printed whole when it ends (--output-sync);
# then the SIMD paths.
test: lint
	@$(MAKE) --no-print-directory -j2 --output-sync=target typecheck pytest
	@$(MAKE) --no-print-directory simd-paths

# What users install (docs/install.md). `make wheel` builds the sdist and, from it, the
# wheel with pip's build isolation (as `pip install` does: nothing of .venv is used), then
# auditwheel repairs it to a manylinux tag. The pin wheel's libraries (Pinocchio, Boost,
# urdfdom, coal: site-packages/cmeel.prefix/lib) are not vendored: cukekin depends on pin
# and finds them beside itself at run time.
# The packaging tools live in a venv of their own (build/tools), so `make install-check`
# can build while `make install` fills .venv (.ci/run runs the two at once).
WHEEL_TOOLS := 'scikit-build-core>=0.12' 'auditwheel>=6.1' 'patchelf>=0.17'
TOOLS := build/tools
TOOLS_BIN := $(TOOLS)/bin
WHEEL_PY ?= $(TOOLS_BIN)/python
CMEEL_LIBS := 'libpinocchio_*' 'libboost_*' 'liburdfdom_*' 'libconsole_bridge*' \
	'libtinyxml2*' 'libcoal*' 'liboctomap*' 'liboctomath*' 'libassimp*' 'libqhull*' 'libz.so*'
$(TOOLS)/.installed:
	$(PYTHON) -m venv $(TOOLS)
	$(TOOLS_BIN)/python -m pip install --quiet --upgrade pip
	$(TOOLS_BIN)/python -m pip install --quiet $(WHEEL_TOOLS)
	mkdir -p dist && touch $@

# The sdist needs only the backend (an sdist compiles nothing): no isolated environment.
SDIST := $(TOOLS_BIN)/python -c "import sys; from scikit_build_core.build import build_sdist; print(build_sdist(sys.argv[1]))"
sdist: $(TOOLS)/.installed
	$(SDIST) dist

wheel: $(TOOLS)/.installed
	rm -rf build/wheelhouse
	$(SDIST) build/wheelhouse
	$(WHEEL_PY) -m pip wheel --quiet --no-deps --wheel-dir build/wheelhouse build/wheelhouse/cukekin-*.tar.gz
	cp build/wheelhouse/cukekin-*.tar.gz dist/
	$(MAKE) --no-print-directory repair RAW=$$(ls build/wheelhouse/cukekin-*.whl)

# auditwheel: the manylinux tag the wheel's libraries allow, Pinocchio & co. not vendored.
repair: $(TOOLS)/.installed
	PATH="$(abspath $(TOOLS_BIN)):$$PATH" $(TOOLS_BIN)/auditwheel repair --wheel-dir dist $(addprefix --exclude ,$(CMEEL_LIBS)) $(RAW)
	$(TOOLS_BIN)/auditwheel show dist/$$(basename $(RAW) | sed 's/linux_x86_64/*manylinux*/')

# One repaired wheel for each Python that pin has wheels for (pyenv's 3.11, 3.12, 3.13).
WHEEL_PYTHONS ?= 3.11 3.12 3.13
wheels: $(TOOLS)/.installed
	for v in $(WHEEL_PYTHONS); do \
	  py=python$$v; $$py -c pass 2>/dev/null || \
	    py=$$(PYENV_VERSION=$$(pyenv versions --bare | grep "^$$v" | tail -n 1) pyenv which python$$v) || \
	    { echo "no python$$v: install it (pyenv install $$v) or set WHEEL_PYTHONS"; exit 1; }; \
	  $(MAKE) --no-print-directory wheel WHEEL_PY=$$py || exit 1; \
	done
	ls -l dist/*.whl

# The installs of docs/install.md, as a user makes them, each in a fresh venv and checked
# from outside the tree (tests/test_wheel.py): the sdist with pip's build isolation, and
# the repaired wheel with no compiler on PATH. .ci/run runs it after `make test`.
# `install-check-build` makes the installs, `install-check-test` checks them (it needs .venv).
INSTALL_CHECK_DIR := build/install-check
install-check: install-check-build install-check-test
install-check-build: $(TOOLS)/.installed
	bash .ci/install-check $(INSTALL_CHECK_DIR)
install-check-test: $(STAMP)
	CUKEKIN_WHEEL_TEST=1 CUKEKIN_SDIST="$$(ls $(abspath dist)/cukekin-*.tar.gz)" \
	  CUKEKIN_WHEEL="$$(ls $(abspath dist)/cukekin-*manylinux*.whl)" \
	  CUKEKIN_VENVS="$(abspath $(INSTALL_CHECK_DIR))/from-sdist $(abspath $(INSTALL_CHECK_DIR))/from-wheel" \
	  $(PY) -m pytest -q -s -p no:cacheprovider tests/test_wheel.py

# The benchmarks of benchmarks/, without asv building environments.
bench: $(STAMP)
	$(PY) benchmarks/run.py

# Regenerate the committed URDF and the docs' figures.
urdf: $(STAMP)
	$(BIN)/cukekin urdf --output urdf/cucumber_arm.urdf

figures: $(STAMP) browser
	$(PY) docs/make_figures.py

# Headless Chromium for the viewer's browser tests and screenshots (apt, where it is missing).
browser:
	bash .ci/install-chromium

# The kernel tests on a core built with AddressSanitizer and UBSan into build/asan
# (docs/architecture.md): tests/asan/sitecustomize.py puts that build's modules first on
# the import path, libasan is preloaded (Python is not instrumented), leaks are not
# reported (the interpreter keeps its objects at exit). Optional: not part of `make test`.
ASAN_DIR := build/asan
ASAN_TESTS := $(SIMD_TESTS) tests/test_numeric_ik.py tests/test_batched_numeric.py \
	tests/test_ik_solution.py tests/test_single_ik.py tests/test_any_urdf.py \
	tests/test_motion_core.py tests/test_collision_checker.py
# `make asan ASAN_MODULES="_ik_core _kin_core"` sanitizes only those (the others load as usual).
ASAN_MODULES ?=
# Eigen turns off its "malloc is already aligned" shortcut under ASan; the pin wheel's
# uninstrumented libraries keep it, and a Model they allocate is freed by our code.
ASAN_EIGEN := -DEIGEN_MALLOC_ALREADY_ALIGNED=1
ASAN_FLAGS := -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer
asan: $(STAMP)
	cmake -S . -B $(ASAN_DIR) -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
	  -DPython_EXECUTABLE=$(abspath $(PY)) -DCMAKE_CXX_FLAGS="$(ASAN_FLAGS) $(ASAN_EIGEN)" \
	  -DCMAKE_MODULE_LINKER_FLAGS="$(ASAN_FLAGS)" -DCMAKE_SHARED_LINKER_FLAGS="$(ASAN_FLAGS)"
	cmake --build $(ASAN_DIR) $(if $(strip $(ASAN_MODULES)),--target $(ASAN_MODULES))
	CUKEKIN_ASAN_DIR=$(abspath $(ASAN_DIR)) PYTHONPATH=$(abspath tests/asan) \
	  ASAN_OPTIONS=detect_leaks=0 UBSAN_OPTIONS=print_stacktrace=1 \
	  LD_PRELOAD="$$($(CXX) -print-file-name=libasan.so) $$($(CXX) -print-file-name=libubsan.so)" \
	  $(PY) -m pytest -q -p no:cacheprovider $(ASAN_TESTS)

# Type stubs of the compiled extension modules (tests/test_stubs.py checks they are current).
CORE_MODULES := _col_core _ik_core _kin_core _motion_core _pin_core
stubs: $(STAMP)
	for m in $(CORE_MODULES); do $(PY) -m nanobind.stubgen -q -m cukekin.$$m -o src/cukekin/$$m.pyi; done

api: $(STAMP)
	$(PY) docs/make_api.py

clean:
	rm -rf $(VENV) .mypy_cache .ruff_cache .pytest_cache .hypothesis build src/*.egg-info
