# thunnus: the two commands a newcomer needs.
#   make reproduce   create .venv, install, run the paper reproduction, write reports/reproduction
#   make test        create .venv, install, lint with ruff, run the whole test suite
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed
OUT    ?= reports/reproduction

.PHONY: reproduce test lint bench clean

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[dev]'
	touch $(STAMP)

reproduce: $(STAMP)
	$(BIN)/thunnus reproduce --out $(OUT) --overwrite

lint: $(STAMP)
	$(BIN)/ruff check src tests examples bench

test: lint
	$(BIN)/python -m pytest -q

bench: $(STAMP)
	$(BIN)/python bench/bench_simulation.py --write docs/performance.md
	$(BIN)/python bench/bench_tracking.py --write docs/performance.md
	$(BIN)/python bench/bench_fit.py --write docs/performance.md

clean:
	rm -rf $(VENV) reports build src/*.egg-info .pytest_cache .ruff_cache
