# Every target creates or reuses .venv. `make demo` installs only the runtime dependencies; `make test`,
# `make lint`, `make bench` and `make docs` add the extras they need. Each stamp makes a second run fast
# while pyproject.toml has not changed. pip shows what it installs (no --quiet): the first run takes a while.
PY      ?= python3
VENV    := .venv
BIN     := $(VENV)/bin
RUNTIME := $(VENV)/.installed-runtime
TESTENV := $(VENV)/.installed-test
DOCSENV := $(VENV)/.installed-docs
# --no-compile: byte-compiling every installed module up front cost 31 s of CPU on the build machine (56 s
# against 25 s for the runtime install); Python compiles the modules it imports when it first imports them.
# --no-build-isolation: the venv already has the build backend (below), so pip does not build a throw-away
# environment with setuptools in it for ark's own editable wheel (5 s).
PIP     := $(BIN)/python -m pip install --progress-bar on --no-compile --no-build-isolation

.PHONY: demo test lint bench campaign prove mutate docs clean
.DELETE_ON_ERROR:

# The venv is made without ensurepip (7 s: it unpacks an old pip and setuptools) and the installer's own pip
# puts a current pip, setuptools and wheel in it (3 s). A Python whose pip has no --python option falls back
# to ensurepip.
$(BIN)/python:
	$(PY) -m venv --without-pip $(VENV)
	$(PY) -m pip --python $(BIN)/python install --progress-bar on --no-compile pip 'setuptools>=77' wheel \
	  || ($(BIN)/python -m ensurepip && $(BIN)/python -m pip install --no-compile 'setuptools>=77' wheel)

$(RUNTIME): pyproject.toml | $(BIN)/python
	@echo "== installing ark and its runtime dependencies into $(VENV)"
	$(BIN)/python -m pip install --no-compile 'setuptools>=77' wheel  # the build backend, also in an older .venv
	$(PIP) -e .
	touch $@

$(TESTENV): $(RUNTIME)
	@echo "== adding the test and dist extras (pytest, mypy, ruff, playwright, dask)"
	$(PIP) -e '.[test,dist]'
	touch $@

$(DOCSENV): $(RUNTIME)
	@echo "== adding the docs extra (pdoc)"
	$(PIP) -e '.[docs]'
	touch $@

demo: $(RUNTIME)
	$(BIN)/ark demo

test: $(TESTENV)
	$(BIN)/python -m pytest -n auto  # one worker per core (pytest-xdist)
	$(BIN)/python -m pytest -p no:cacheprovider examples --ark-fuzz 12   # a user's controller, checked by the plugin

lint: $(TESTENV)
	$(BIN)/ruff check ark tests bench proofs examples
	$(BIN)/mypy --strict ark

bench: $(TESTENV)
	$(BIN)/python -m bench

# the task campaigns of bench/bench_tasks.py (1,000 static tasks, 500 with people and moving doors)
campaign: $(TESTENV)
	$(BIN)/python -m bench.bench_tasks

prove: $(RUNTIME)
	$(BIN)/ark prove --write-report

# mutmut over the proved code (see [tool.mutmut] in pyproject.toml and proofs/MUTATION.md); slow, not in CI.
# A fresh run (mutants/ removed) on one niced core, then the survivors and mutants no killer reaches.
mutate: $(TESTENV)
	$(PIP) -e '.[mutate]'
	rm -rf mutants
	nice -n 19 timeout 6000 $(BIN)/mutmut run --max-children 1; $(BIN)/mutmut results; $(BIN)/python tests/mutation/summary.py

# the API reference, from the docstrings; any pdoc warning fails the build
docs: $(DOCSENV)
	$(BIN)/python docs/apidoc.py docs/api

clean:
	rm -rf $(VENV) demo-out docs/api .pytest_cache .mypy_cache .hypothesis mutants .ark-cache
