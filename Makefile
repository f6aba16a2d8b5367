# make demo: set up .venv if missing, install bmmplan, run the main job.
# make test: same set-up, then lint, type check and the whole test suite.
VENV ?= .venv
PYTHON ?= python3
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: demo test lint bench clean

$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[test,examples]'
	touch $(STAMP)

demo: $(STAMP)
	$(BIN)/bmmplan solve --out bmmplan-out
	@echo "outputs in bmmplan-out/: solution.json trajectory.csv schedule.png replay.html tree.html"

lint: $(STAMP)
	$(BIN)/ruff check src tests benchmarks scripts examples
	$(BIN)/ruff format --check src tests benchmarks scripts examples
	$(BIN)/mypy src

test: lint
	$(BIN)/pytest -q

bench: $(STAMP)
	$(BIN)/python benchmarks/foundation.py
	$(BIN)/python benchmarks/spatial.py
	$(BIN)/python benchmarks/motion.py

clean:
	rm -rf $(VENV) build *.egg-info
