PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: install run test bench reproduce lint clean

install: $(STAMP)

$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[test]'
	touch $(STAMP)

run: install
	$(BIN)/vehicle-sim reproduce --plots out/reproduce

test: install
	$(BIN)/python -m pytest -q

bench: install
	$(BIN)/python benchmarks/bench_paper.py
	$(BIN)/python benchmarks/bench_vehicle.py

lint: install
	$(BIN)/ruff check vehicle_sim gcs tests benchmarks

clean:
	rm -rf $(VENV) out .pytest_cache
