# Every target creates or reuses .venv and installs the project into it; the stamp
# makes a second run fast when pyproject.toml has not changed.
PY      ?= python3
VENV    := .venv
BIN     := $(VENV)/bin
STAMP   := $(VENV)/.installed

.PHONY: demo test lint bench campaign prove mutate clean

$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PY) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[test,dist]'
	touch $(STAMP)

demo: $(STAMP)
	$(BIN)/ark demo

test: $(STAMP)
	$(BIN)/python -m pytest

lint: $(STAMP)
	$(BIN)/ruff check ark tests bench proofs
	$(BIN)/mypy --strict ark

bench: $(STAMP)
	$(BIN)/python -m bench

# the task campaigns of bench/bench_tasks.py (1,000 static tasks, 500 with people and moving doors)
campaign: $(STAMP)
	$(BIN)/python -m bench.bench_tasks

prove: $(STAMP)
	$(BIN)/ark prove --write-report

# mutmut over the proved code (see [tool.mutmut] in pyproject.toml and proofs/MUTATION.md); slow, not in CI
mutate: $(STAMP)
	$(BIN)/python -m pip install --quiet -e '.[mutate]'
	nice $(BIN)/mutmut run --max-children 2; $(BIN)/mutmut results

clean:
	rm -rf $(VENV) demo-out .pytest_cache .mypy_cache .hypothesis mutants .ark-cache
