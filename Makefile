# The two entry points of the README: `make demo` and `make test`.
# Both set up .venv from a bare Python 3.11 with pip (PYTHON=...): uv, bootstrapped by pip
# from requirements/uv.txt, installs the locked tools of requirements/dev.txt (exact
# versions and hashes: `make lock` writes them, `make upgrade-check` tries the newest),
# then cukekin itself: the wheel `make wheel` builds from the sdist with pip's build
# isolation (one compile serves .venv and `make install-check`), or, after `make develop`,
# an editable install that `make core` rebuilds in place after a C++ change.

PYTHON ?= python3
VENV ?= .venv
BIN := $(VENV)/bin
PY := $(BIN)/python
STAMP := $(VENV)/.installed
# The locks (requirements/*.txt); `make upgrade-check` points this at newer ones.
LOCK ?= requirements

.PHONY: demo test durations install-check install-check-build install-check-test sdist wheel wheel-build wheels repair lint typecheck pytest simd-paths bench urdf figures browser api install develop undevelop core stubs lock upgrade-check clean asan

# uv runs with this machine's pip settings (indexes, find-links, constraints: .ci/uv.py).
UV_HOME ?= build/uv
UV_BIN := $(UV_HOME)/bin/uv
UV := $(UV_HOME)/bin/python .ci/uv.py $(abspath $(UV_BIN)) $(UV_HOME)/bin/python
$(UV_BIN): $(LOCK)/uv.txt
	rm -rf $(UV_HOME)
	$(PYTHON) -m venv $(UV_HOME)
	$(UV_HOME)/bin/python -m pip install --quiet --require-hashes --no-deps -r $(LOCK)/uv.txt
	touch $@

# Resolve requirements/*.txt anew from requirements/*.in and pyproject.toml (.ci/lock).
lock: | $(UV_BIN)
	UV="$(UV)" bash .ci/lock $(if $(UPGRADE),--upgrade)

# Newest versions within the ranges, in venvs of their own under build/upgrade: the whole
# `make test` on them, then what changed against the lock (docs/install.md).
upgrade-check: | $(UV_BIN)
	UV="$(UV)" bash .ci/upgrade-check

$(PY): | $(UV_BIN)
	$(PYTHON) -m venv --without-pip $(VENV)

# What the core is built from: a change here rebuilds the wheel (or the editable build).
CORE_SOURCES := pyproject.toml CMakeLists.txt $(shell find src -type f -not -path '*/__pycache__/*' 2>/dev/null)
# What an editable install must rebuild for (it reads the Python files from src/).
CPP_SOURCES := pyproject.toml CMakeLists.txt $(shell find src/core -type f 2>/dev/null)
# `make develop` leaves this marker: .venv then holds an editable install.
EDITABLE_MARK := $(VENV)/.editable
EDITABLE := SKBUILD_BUILD_DIR=$(abspath $(VENV))/build $(PY) -m pip install --quiet --no-deps --no-build-isolation -e .
PYTAG := $(shell $(PYTHON) -c "import sys; print('cp%d%d' % sys.version_info[:2])" 2>/dev/null)
VERSION := $(shell sed -n 's/^__version__ = "\(.*\)"/\1/p' src/cukekin/__init__.py)
# Where `make wheel` writes (`make upgrade-check` points it elsewhere), and its mark: the
# sdist, the wheel pip built from it (raw/) and the repaired wheel.
DIST ?= dist
WHEEL_STAMP := $(DIST)/.wheel-$(VERSION)-$(PYTAG)
WHEEL := $(DIST)/cukekin-$(VERSION)-$(PYTAG)-$(PYTAG)-manylinux*.whl

# The locked tools first (uv pip sync: exactly the lock, nothing else), then cukekin: the
# two run at once under `make -j2` (.ci/run), the compile beside the downloads.
$(VENV)/.locked: $(LOCK)/dev.txt | $(PY)
	@[ "$(PYTAG)" = cp311 ] || [ "$(LOCK)" != requirements ] || { echo "requirements/ is locked \
	for CPython 3.11 and $(PYTHON) is $(PYTAG): use python3.11, or lock for it (docs/install.md)"; exit 1; }
	$(UV) pip sync --quiet --python $(PY) --require-hashes $(LOCK)/dev.txt
	rm -f $(VENV)/.bench
	touch $@

ifeq ($(wildcard $(EDITABLE_MARK)),)
$(STAMP): $(VENV)/.locked $(WHEEL_STAMP)
	$(UV) pip install --quiet --python $(PY) --no-deps --reinstall $$(ls $(WHEEL))
	touch $@
else
$(STAMP): $(VENV)/.locked $(CPP_SOURCES)
	$(EDITABLE)
	touch $@
endif

install: $(STAMP)

# Switch .venv to an editable install (the build requirements are in the lock), built in
# $(VENV)/build; `make undevelop` switches back to the wheel.
develop: | $(PY)
	touch $(EDITABLE_MARK)
	rm -f $(STAMP)
	$(MAKE) --no-print-directory install

undevelop:
	rm -f $(EDITABLE_MARK) $(STAMP)
	$(MAKE) --no-print-directory install

core: $(VENV)/.locked
	$(EDITABLE)
	touch $(EDITABLE_MARK) $(STAMP)

demo: $(STAMP)
	$(BIN)/cukekin demo --figure build/demo.png

lint: $(STAMP)
	$(BIN)/ruff check src tests benchmarks docs .ci
	$(BIN)/ruff format --check src tests benchmarks docs .ci

typecheck: $(STAMP)
	$(BIN)/mypy --strict src tests .ci/uv.py .ci/lock_diff.py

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
	tests/test_simd.py::test_the_core_runs_one_path_and_it_is_the_one_asked_for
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
# wheel with pip's build isolation (as `pip install` does: nothing of .venv is used; the
# build requirements pinned by requirements/build.txt through PIP_BUILD_CONSTRAINT), then
# auditwheel repairs it to a manylinux tag. The pin wheel's libraries (Pinocchio, Boost,
# urdfdom, coal: site-packages/cmeel.prefix/lib) are not vendored: cukekin depends on pin
# and finds them beside itself at run time. The wheel pip built (dist/raw/) is kept too:
# it is what `pip install <sdist>` installs, and `make install-check` installs it so.
# The packaging tools live in a venv of their own (build/tools, requirements/tools.txt).
TOOLS ?= build/tools-$(PYTAG)
TOOLS_BIN := $(TOOLS)/bin
WHEEL_PY ?= $(TOOLS_BIN)/python
CMEEL_LIBS := 'libpinocchio_*' 'libboost_*' 'liburdfdom_*' 'libconsole_bridge*' \
	'libtinyxml2*' 'libcoal*' 'liboctomap*' 'liboctomath*' 'libassimp*' 'libqhull*' 'libz.so*'
$(TOOLS)/.installed: $(LOCK)/tools.txt | $(UV_BIN)
	rm -rf $(TOOLS)
	$(PYTHON) -m venv --without-pip $(TOOLS)
	$(UV) pip sync --quiet --python $(TOOLS_BIN)/python --require-hashes $(LOCK)/tools.txt
	touch $@

# The sdist needs only the backend (an sdist compiles nothing): no isolated environment.
SDIST := $(TOOLS_BIN)/python -c "import sys; from scikit_build_core.build import build_sdist; print(build_sdist(sys.argv[1]))"
sdist: $(TOOLS)/.installed
	$(SDIST) $(DIST)

wheel: $(WHEEL_STAMP)
$(WHEEL_STAMP): $(TOOLS)/.installed $(LOCK)/build.txt $(CORE_SOURCES)
	$(MAKE) --no-print-directory wheel-build
	touch $@

# scikit-build-core says what the compile is doing only when asked: VERBOSE=1 shows it.
PIP_WHEEL_QUIET := $(if $(VERBOSE),-v --config-settings=build.verbose=true,--quiet)
# Older versions' and this Python's earlier wheels are removed first: one of each is left.
HOUSE := build/wheelhouse-$(PYTAG)
wheel-build: $(TOOLS)/.installed
	rm -rf $(HOUSE) && mkdir -p $(DIST)/raw
	rm -f $(DIST)/cukekin-*-$(PYTAG)-*.whl $(DIST)/raw/cukekin-*-$(PYTAG)-*.whl $(DIST)/.wheel-*-$(PYTAG)
	find $(DIST) -name 'cukekin-*' -not -name 'cukekin-$(VERSION)[-.]*' -delete
	$(SDIST) $(HOUSE)
	PIP_BUILD_CONSTRAINT=$(abspath $(LOCK)/build.txt) $(WHEEL_PY) -m pip wheel $(PIP_WHEEL_QUIET) \
	  --no-deps --wheel-dir $(HOUSE) $(HOUSE)/cukekin-*.tar.gz
	cp $(HOUSE)/cukekin-*.tar.gz $(DIST)/
	cp $(HOUSE)/cukekin-*.whl $(DIST)/raw/
	$(MAKE) --no-print-directory repair RAW=$$(ls $(HOUSE)/cukekin-*.whl)

# auditwheel: the manylinux tag the wheel's libraries allow, Pinocchio & co. not vendored.
repair: $(TOOLS)/.installed
	rm -f $(DIST)/$$(basename $(RAW) | cut -d- -f1-4)-*manylinux*.whl
	PATH="$(abspath $(TOOLS_BIN)):$$PATH" $(TOOLS_BIN)/auditwheel repair --wheel-dir $(DIST) $(addprefix --exclude ,$(CMEEL_LIBS)) $(RAW)
	$(TOOLS_BIN)/auditwheel show $(DIST)/$$(basename $(RAW) | sed 's/linux_x86_64/*manylinux*/')

# One repaired wheel for each Python that pin has wheels for (pyenv's 3.11, 3.12, 3.13).
WHEEL_PYTHONS ?= 3.11 3.12 3.13
wheels:
	for v in $(WHEEL_PYTHONS); do \
	  py=python$$v; $$py -c pass 2>/dev/null || \
	    py=$$(PYENV_VERSION=$$(pyenv versions --bare | grep "^$$v" | tail -n 1) pyenv which python$$v) || \
	    { echo "no python$$v: install it (pyenv install $$v) or set WHEEL_PYTHONS"; exit 1; }; \
	  $(MAKE) --no-print-directory wheel PYTHON=$$py || exit 1; \
	done
	ls -l $(DIST)/*.whl

# The installs of docs/install.md, as a user makes them, each in a fresh venv and checked
# from outside the tree (tests/test_wheel.py): the wheel pip built from the sdist in its
# build isolation, and the repaired wheel with no compiler on PATH. .ci/run runs it after
# `make test`. `install-check-build` makes the installs from what `make wheel` built (no
# second compile), `install-check-test` checks them (it needs .venv).
INSTALL_CHECK_DIR ?= build/install-check
install-check:
	$(MAKE) --no-print-directory install-check-build
	$(MAKE) --no-print-directory install-check-test
install-check-build: $(WHEEL_STAMP) | $(UV_BIN)
	UV="$(UV)" LOCK=$(LOCK) PYTHON=$(PYTHON) DIST=$(DIST) VERSION=$(VERSION) \
	  bash .ci/install-check $(INSTALL_CHECK_DIR)
install-check-test: $(STAMP)
	CUKEKIN_WHEEL_TEST=1 CUKEKIN_SDIST="$$(ls $(abspath $(DIST))/cukekin-$(VERSION).tar.gz)" \
	  CUKEKIN_WHEEL="$$(ls $(abspath $(WHEEL)))" \
	  CUKEKIN_VENVS="$(abspath $(INSTALL_CHECK_DIR))/from-sdist $(abspath $(INSTALL_CHECK_DIR))/from-wheel" \
	  $(PY) -m pytest -q -s -p no:cacheprovider tests/test_wheel.py

# The benchmarks of benchmarks/, without asv building environments.
# The baselines (roboticstoolbox, OMPL, asv, ...) from requirements/bench.txt, at dev.txt's
# versions, added to .venv (the next sync of the lock takes them out again).
$(VENV)/.bench: $(LOCK)/bench.txt $(STAMP)
	$(UV) pip install --quiet --python $(PY) --require-hashes -r $(LOCK)/bench.txt
	touch $@

bench: $(STAMP) $(VENV)/.bench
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
# Eigen turns off its "malloc is already aligned" shortcut under ASan; the pin wheel's
# uninstrumented libraries keep it, and a Model they allocate is freed by our code.
ASAN_EIGEN := -DEIGEN_MALLOC_ALREADY_ALIGNED=1
ASAN_FLAGS := -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer
asan: $(STAMP)
	cmake -S . -B $(ASAN_DIR) -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
	  -DPython_EXECUTABLE=$(abspath $(PY)) -DCMAKE_CXX_FLAGS="$(ASAN_FLAGS) $(ASAN_EIGEN)" \
	  -DCMAKE_MODULE_LINKER_FLAGS="$(ASAN_FLAGS)" -DCMAKE_SHARED_LINKER_FLAGS="$(ASAN_FLAGS)"
	cmake --build $(ASAN_DIR) --target _core
	CUKEKIN_ASAN_DIR=$(abspath $(ASAN_DIR)) PYTHONPATH=$(abspath tests/asan) \
	  ASAN_OPTIONS=detect_leaks=0 UBSAN_OPTIONS=print_stacktrace=1 \
	  LD_PRELOAD="$$($(CXX) -print-file-name=libasan.so) $$($(CXX) -print-file-name=libubsan.so)" \
	  $(PY) -m pytest -q -p no:cacheprovider $(ASAN_TESTS)

# Type stubs of the compiled extension module and its submodules, one tree
# src/cukekin/_core/ (tests/test_stubs.py checks they are current).
stubs: $(STAMP)
	rm -rf src/cukekin/_core
	$(PY) -m nanobind.stubgen -q -r -m cukekin._core -O src/cukekin

api: $(STAMP)
	$(PY) docs/make_api.py

clean:
	rm -rf $(VENV) dist .mypy_cache .ruff_cache .pytest_cache .hypothesis build src/*.egg-info
