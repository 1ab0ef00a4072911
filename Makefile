# The two commands of the README: `make demo` and `make test`.
# Both set up what is missing (Debian's libgsl-dev, a virtualenv in .venv with
# the package installed editable) and then do their job.

PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.zener-installed

.PHONY: demo test setup gsl ctest pytest clean

demo: setup
	$(BIN)/zener sweep --N 3 --xi0 0.1 --gamma -0.1 --X0 1 --omega 0.1:100:200 --log --out sweep.csv
	@echo "demo: the Fig. 18(a) sweep is in $(CURDIR)/sweep.csv"

test: setup ctest pytest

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
	$(BIN)/python -m pip install -q --no-build-isolation -e ".[test,grid]"
	touch $(STAMP)

ctest: setup
	$(BIN)/cmake -S . -B build/ctest -G Ninja -DCMAKE_MAKE_PROGRAM=$(CURDIR)/$(BIN)/ninja >/dev/null
	$(BIN)/cmake --build build/ctest
	$(BIN)/ctest --test-dir build/ctest --output-on-failure

pytest: setup
	$(BIN)/python -m pytest -q

clean:
	rm -rf build $(VENV) sweep.csv
