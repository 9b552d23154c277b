# Two entry points (README): `make report` and `make test`. Each creates the virtual
# environment on first use, so a fresh clone needs only a Python from 3.11 to 3.13.
# PYTHON chooses the interpreter (make test PYTHON=python3.13); by default the first of
# python3.11, python3.12, python3.13, python3 that is 3.11 or newer. VENV names the folder.
PYTHON ?= $(shell for p in python3.11 python3.12 python3.13 python3; do \
	$$p -c 'import sys; sys.exit(sys.version_info < (3, 11))' >/dev/null 2>&1 && { echo $$p; break; }; done)
VENV ?= .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed
# Tests on every core, one test file per worker (module fixtures are computed once).
PYTEST := $(PY) -m pytest -q -n auto --dist loadfile

.PHONY: report test test-fast bench bench-quick clean

$(STAMP): pyproject.toml
	@test -n "$(PYTHON)" || { echo "error: no Python 3.11 or newer found; set PYTHON=/path/to/python3.X" >&2; exit 2; }
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e '.[test]'
	touch $(STAMP)

report: $(STAMP)
	$(PY) -m validation report --out reports --bench reports/bench/bench.json
	$(PY) -m validation lesson --out reports/lesson
	$(PY) docs/measurements.py fragments

test: $(STAMP)
	$(PYTEST)

# The tests without the long runs (marker `slow`): a third of `make test`'s time (README).
test-fast: $(STAMP)
	$(PYTEST) -m "not slow"

# Full work-precision benchmark (several minutes, by hand); writes reports/bench/ for the report
# and ships its calibration of the cost estimate (validation/pipeline/cost.py reads it); then the
# full hard-case design of the error estimate (printed, and written to docs/data/hard-cases.json
# for docs/design.md section 7; `make report` refreshes the docs).
bench: $(STAMP)
	$(PY) -m validation bench --out reports/bench
	cp reports/bench/calibration.json validation/pipeline/calibration.json
	$(PY) docs/measurements.py hard-cases --write

# The quick form CI runs after the tests, in a scratch folder that is removed afterwards.
bench-quick: $(STAMP)
	@scratch=$$(mktemp -d) && trap 'rm -rf "$$scratch"' EXIT && \
	$(PY) -m validation bench --quick --out "$$scratch" --store "$$scratch/store"

clean:
	rm -rf $(VENV)
