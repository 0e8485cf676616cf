# The two commands of the README, plus bench and lint. Each creates .venv on first use.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed

.PHONY: demo test bench lint clean

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip

# After installing, the numba kernels are compiled once into their on-disk cache (about a
# minute on 2 cores), so that the test workers and seed pools load them, not each compile.
$(STAMP): $(BIN)/python pyproject.toml
	$(BIN)/python -m pip install --quiet -e '.[dev]'
	$(BIN)/python -m interact.precompile
	touch $(STAMP)

# Exit status 3 means "ran and wrote its results, but some paper claims do not hold"
# (the claims and the reasons are in metrics.json and the experiment's docs page).
demo: $(STAMP)
	$(BIN)/interact run capisani2012 --quick --progress --out results/capisani2012; \
	status=$$?; [ $$status -eq 0 ] || [ $$status -eq 3 ]

# One pytest worker per core; each test file stays on one worker (its experiment fixture
# runs once), the longest files first (tests/conftest.py), and the experiments' seed
# pools share the same cores.
test: $(STAMP)
	$(BIN)/python -m pytest -q -n auto --dist loadfile --no-loadscope-reorder

bench: $(STAMP)
	$(BIN)/python benchmarks/run_all.py

lint: $(STAMP)
	$(BIN)/ruff check interact experiments tests benchmarks
	$(BIN)/mypy interact

clean:
	rm -rf $(VENV) results build *.egg-info .pytest_cache .mypy_cache .ruff_cache
