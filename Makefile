# trimopt: `make demo` and `make test` are all a new user needs.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed-stamp

.PHONY: demo test docs bench lint clean mutants

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[test,jsbsim,airfoil,docs]'
	touch $(STAMP)

demo: $(STAMP)
	$(BIN)/trimopt demo --out report

# The suite runs in parallel (pytest-xdist): one worker per core, at most 4, each test
# file on one worker (its module fixtures are built once). TEST_WORKERS=0 runs serially.
TEST_WORKERS ?= auto
test: $(STAMP)
	$(BIN)/ruff check trimopt tests benchmarks
	$(BIN)/python -m pytest -q -m "not slow" -n $(TEST_WORKERS) --maxprocesses 4 --dist loadfile

# The API reference and the docs/ pages (Sphinx, MyST, numpydoc) into docs/_build/html,
# warnings as errors; `make test` builds the same (tests/test_docs_build.py).
docs: $(STAMP)
	$(BIN)/python -m sphinx -W --keep-going -q -b html docs docs/_build/html

bench: $(STAMP)
	for b in benchmarks/*.py; do $(BIN)/python $$b || exit 1; done

# Mutation score of the core numerical modules (long; separate from `make test`).
# SAMPLE mutants drawn per module; the result tables go to build/mutants/.
SAMPLE ?= 40
mutants: $(STAMP)
	$(BIN)/python -m pip install --quiet -e '.[mutation]'
	$(BIN)/python tests/mutation/mutants.py --sample $(SAMPLE)

lint: $(STAMP)
	$(BIN)/ruff check trimopt tests benchmarks

clean:
	rm -rf $(VENV) report build *.egg-info docs/_build docs/api/generated
