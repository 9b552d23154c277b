# Two entry points (README): `make report` and `make test`. Each creates the
# virtual environment on first use, so a fresh clone needs only Python 3.11.
PYTHON ?= python3.11
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed

.PHONY: report test bench bench-quick clean

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e '.[test]'
	touch $(STAMP)

report: $(STAMP)
	$(PY) -m validation report

test: $(STAMP)
	$(PY) -m pytest -q

# Full work-precision benchmark (several minutes, by hand); writes reports/bench/ for the report.
bench: $(STAMP)
	$(PY) -m validation bench --out reports/bench

# The quick form CI runs after the tests; its files go to a scratch folder.
bench-quick: $(STAMP)
	$(PY) -m validation bench --quick --out $$(mktemp -d)

clean:
	rm -rf $(VENV)
