# The two commands of the README: `make demo` and `make test`.
# Both set up what is missing (Debian's libgsl-dev, a virtualenv in .venv with
# the package installed editable) and then do their job.

PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.zener-installed

.PHONY: demo test setup gsl chromium ctest pytest screenshot lint docs fuzz sanitizers wheel wheel-test clean

# The paper's Fig. 18: two 200-point rkf45 sweeps of the C engine against HBM.
demo: setup
	$(BIN)/zener figure 18 --out fig18.png --csv sweep
	@echo "demo: wrote $(CURDIR)/fig18.png and the sweeps $(CURDIR)/sweep_gamma-0.1.csv, $(CURDIR)/sweep_gamma0.01.csv"

test: setup chromium ctest pytest

setup: gsl $(STAMP)

# GSL from Debian when gsl-config is missing (needs root, as on CI).
gsl:
	@command -v gsl-config >/dev/null 2>&1 || { \
	  echo "gsl-config not found: installing Debian's libgsl-dev"; \
	  apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq libgsl-dev; }

# Editable install; the extension rebuilds itself on import when csrc/ changes.
$(STAMP): pyproject.toml CMakeLists.txt
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install -q --upgrade pip
	$(BIN)/python -m pip install -q "scikit-build-core>=0.10" "cffi>=1.16" cmake ninja
	$(BIN)/python -m pip install -q --no-build-isolation -e ".[test,grid,explore]"
	touch $(STAMP)

ctest: setup
	$(BIN)/cmake -S . -B build/ctest -G Ninja -DCMAKE_MAKE_PROGRAM=$(CURDIR)/$(BIN)/ninja >/dev/null
	$(BIN)/cmake --build build/ctest
	$(BIN)/ctest --test-dir build/ctest --output-on-failure

# The explorer's browser tests (tests/test_explorer_browser.py) fail rather than skip here
# when no Chromium is found.
pytest: setup
	ZENER_BROWSER_TESTS=required $(BIN)/python -m pytest -q

# Debian's Chromium for the explorer's browser tests, when missing (needs root, as on CI);
# Playwright (the `test` extra) drives it: its own browser download is not used.
chromium:
	@test -x /usr/lib/chromium/chromium || command -v chromium >/dev/null 2>&1 || { \
	  echo "chromium not found: installing Debian's chromium"; \
	  apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium; }

# The explorer's screenshot in the docs (docs/_static/explorer.png), taken by the browser
# test that loads the page.
screenshot: setup chromium
	ZENER_BROWSER_TESTS=required ZENER_SCREENSHOT=$(CURDIR)/docs/_static/explorer.png \
	  $(BIN)/python -m pytest -q tests/test_explorer_browser.py -k loads

# ruff (lint and format check) and mypy on the package, at the versions of the `lint` extra
# (pyproject.toml), installed when missing.
lint: setup
	@$(BIN)/python -c "import subprocess, sys, tomllib; \
	  deps = tomllib.load(open('pyproject.toml', 'rb'))['project']['optional-dependencies']['lint']; \
	  subprocess.check_call([sys.executable, '-m', 'pip', 'install', '-q', *deps])"
	$(BIN)/ruff check zener
	$(BIN)/ruff format --check zener
	$(BIN)/mypy

# The sdist and a manylinux wheel in dist/: `python -m build` (the wheel built from the
# sdist, in its own build environment), then `auditwheel repair` copies libgsl and
# libgslcblas into the wheel (zener.libs/) and points the extension's RPATH at them; the
# manylinux tag is the oldest glibc the binaries allow.  The `wheel` extra's packages
# (build, auditwheel, and patchelf, which auditwheel runs: Debian 12's 0.14.3 is older than
# it accepts; pyproject.toml) are installed when missing.
wheel: setup
	@$(BIN)/python -c "import build, auditwheel" 2>/dev/null && test -x $(BIN)/patchelf || $(BIN)/python -c "import subprocess, sys, tomllib; \
	  deps = tomllib.load(open('pyproject.toml', 'rb'))['project']['optional-dependencies']['wheel']; \
	  subprocess.check_call([sys.executable, '-m', 'pip', 'install', '-q', *deps])"
	rm -rf dist build/dist
	$(BIN)/python -m build --outdir build/dist .
	PATH=$(CURDIR)/$(BIN):$$PATH $(BIN)/auditwheel repair --wheel-dir dist build/dist/*.whl
	cp build/dist/*.tar.gz dist/
	$(BIN)/auditwheel show dist/*.whl
	@ls -l dist

# The wheel in a fresh virtualenv, installed with `pip install --no-index` from a wheelhouse
# of its dependencies, and a sweep, an hb curve and a figure run there with no compiler and
# no gsl-config on PATH (tools/wheel_smoke.sh).
wheel-test: wheel
	tools/wheel_smoke.sh $(BIN)/python

# The documentation site (Sphinx, docs/conf.py) into docs/_build/html, warnings as errors;
# sphinx-gallery runs every script of examples/.  Installs the `docs` extra's packages
# (listed once, in pyproject.toml) if they are missing.
docs: setup
	@$(BIN)/python -c "import sphinx, pydata_sphinx_theme, numpydoc, sphinx_gallery, myst_parser" \
	  2>/dev/null || $(BIN)/python -c "import subprocess, sys, tomllib; \
	  deps = tomllib.load(open('pyproject.toml', 'rb'))['project']['optional-dependencies']['docs']; \
	  subprocess.check_call([sys.executable, '-m', 'pip', 'install', '-q', *deps])"
	rm -rf docs/_build docs/auto_examples
	$(BIN)/python -m sphinx -W --keep-going -q -b html docs docs/_build/html
	@echo "docs: $(CURDIR)/docs/_build/html/index.html"

# The C tests and the fuzz harness (csrc/tests/) under AddressSanitizer and
# UndefinedBehaviorSanitizer, with float-cast-overflow, which gcc leaves out of
# "undefined" (a double beyond INT_MAX converted to int): any report stops the run and
# fails it.  The harness runs for FUZZ_SECONDS (FUZZ_SEED replays a run; it prints its seed).
FUZZ_SECONDS ?= 60
FUZZ_SEED ?=
SANITIZE := -fsanitize=address,undefined,float-cast-overflow -fno-sanitize-recover=all \
            -fno-omit-frame-pointer
SAN_ENV := ASAN_OPTIONS=abort_on_error=0:halt_on_error=1:detect_leaks=1 \
           UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
fuzz: setup sanitizers
	$(BIN)/cmake -S . -B build/fuzz -G Ninja -DCMAKE_MAKE_PROGRAM=$(CURDIR)/$(BIN)/ninja \
	  -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_C_FLAGS="$(SANITIZE)" \
	  -DCMAKE_EXE_LINKER_FLAGS="$(SANITIZE)" >/dev/null
	$(BIN)/cmake --build build/fuzz
	$(SAN_ENV) $(BIN)/ctest --test-dir build/fuzz --output-on-failure
	$(SAN_ENV) build/fuzz/fuzz_zener $(FUZZ_SECONDS) $(FUZZ_SEED)

# gcc's sanitizer runtimes (libasan, libubsan) come with Debian's libgcc-N-dev.
sanitizers:
	@echo 'int main(void){return 0;}' | $(CC) -x c $(SANITIZE) -o /dev/null - 2>/dev/null || { \
	  echo "gcc cannot link $(SANITIZE): installing its sanitizer runtimes"; \
	  apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq \
	    libgcc-$$($(CC) -dumpversion | cut -d. -f1)-dev; }

# The benchmark suite of bench/ (bench/README.md), from this checkout, each script in
# its default mode (about 15 minutes on 2 cores); writes bench/results/.  The bench extra
# (SciPy, pygslodeiv2, numba, numbalsoda) is installed first when it is missing:
# numbalsoda is a source distribution built by CMake with Debian's gfortran (in its own
# build environment); pygslodeiv2's setup.py imports NumPy and Cython, so the rest builds
# without isolation.
.PHONY: bench
bench: setup
	@command -v gfortran >/dev/null 2>&1 || { \
	  echo "gfortran not found: installing Debian's gfortran (numbalsoda needs it)"; \
	  apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq gfortran; }
	$(BIN)/python -c "import scipy, pygslodeiv2, numbalsoda" 2>/dev/null || { \
	  $(BIN)/python -m pip install -q cython setuptools wheel numba numbalsoda && \
	  $(BIN)/python -m pip install -q --no-build-isolation -e ".[bench]"; }
	@# bench_steppers.py's further peers, each optional (the script says which it lacks)
	$(BIN)/python -c "import sksundae, jax, diffrax, jitcode" 2>/dev/null || \
	  $(BIN)/python -m pip install -q scikit-sundae==1.2.0 jax==0.10.2 jaxlib==0.10.2 \
	    diffrax==0.7.2 jitcode==1.7.3 || echo "bench: some optional peers did not install"
	@command -v valgrind >/dev/null 2>&1 || { \
	  echo "valgrind not found: installing Debian's valgrind (bench_steppers.py --callgrind)"; \
	  apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq valgrind; }
	$(BIN)/python bench/bench_sweep.py
	$(BIN)/python bench/bench_periodic.py
	$(BIN)/python bench/bench_multishoot.py
	$(BIN)/python bench/bench_hbm.py
	$(BIN)/python bench/bench_hb.py
	$(BIN)/python bench/bench_branches.py
	$(BIN)/python bench/bench_design.py
	$(BIN)/python bench/bench_steppers.py --callgrind
	$(BIN)/python bench/bench_steppers.py
	$(BIN)/python bench/bench_grid.py
	$(BIN)/python bench/bench_basin.py

clean:
	rm -rf build dist $(VENV) fig18.png sweep_gamma*.csv
