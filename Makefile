# photogram: the two quick-start commands are `make demo` and `make test`.
PYTHON ?= python3
VENV ?= .venv
BIN := $(VENV)/bin

.PHONY: demo test lint bench clean

# `make demo` installs the base dependencies only (what the demo needs); the test, lint and benchmark
# targets add the extras (pytest, ruff, pycolmap, pyceres, poselib, dask, torch...)
$(BIN)/.installed: pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e .
	touch $@

$(BIN)/.installed-dev: $(BIN)/.installed
	$(BIN)/python -m pip install --quiet -e ".[dev,dask,radiance]"
	touch $@

demo: $(BIN)/.installed  ## install (base dependencies), then run the embedded synthetic reconstruction demo
	$(BIN)/photogram demo

# headless Chromium for the report tests (Debian's packages); without it those tests skip and say why
$(VENV)/.browser: | $(BIN)/.installed-dev
	@command -v chromium >/dev/null && command -v chromedriver >/dev/null || \
	  apt-get install -y -q chromium chromium-driver >/dev/null 2>&1 || \
	  (apt-get update -q >/dev/null 2>&1 && apt-get install -y -q chromium chromium-driver >/dev/null 2>&1) || \
	  echo "note: could not install chromium + chromium-driver; the report's browser tests will skip"
	@touch $@

test: $(BIN)/.installed-dev $(VENV)/.browser  ## install, then lint and run the whole test suite (slow real-data tests included)
	$(BIN)/ruff check --output-format concise .
	$(BIN)/python -m pytest -q

lint: $(BIN)/.installed-dev
	$(BIN)/ruff check --output-format concise .

bench: $(BIN)/.installed-dev  ## side-by-side benchmarks against the peers; each ends with a RESULT line
	$(BIN)/python benchmarks/minimal_solvers.py
	$(BIN)/python benchmarks/two_view.py
	$(BIN)/python benchmarks/bal.py
	$(BIN)/python benchmarks/stereo.py

clean:
	rm -rf $(VENV) .pytest_cache .ruff_cache build *.egg-info src/*.egg-info
