PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: install browser run test test-gcs docs bench reproduce lint clean

install: $(STAMP)

$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[all,docs,test]'
	@$(MAKE) --no-print-directory browser
	touch $(STAMP)

# The web face's browser test (tests/loopback/gcs/tui/test_tui_web.py) drives Debian's
# chromium through Playwright (Playwright's own browser download cannot work offline): as
# root it is installed with apt-get when missing; otherwise a line says what to install.
CHROMIUM ?= /usr/bin/chromium
browser:
	@if [ ! -x $(CHROMIUM) ]; then \
	    if [ "$$(id -u)" = 0 ] && command -v apt-get >/dev/null; then \
	        apt-get update -q && DEBIAN_FRONTEND=noninteractive apt-get install -y -q chromium; \
	    else echo "make: $(CHROMIUM) missing (the browser test fails without it): apt-get install chromium" >&2; fi; \
	fi

# The main job: a simulated vehicle on loopback and the paper's 25 m geocentric circle. In a
# terminal: the terminal ground station (gcs tui) with the plan loaded; `f` flies it, ctrl+q
# quits and stops the simulator. Not a terminal (scripts, CI): the ground station flies it
# headless and prints its verdict, summary table and plots. The simulator is stopped afterwards.
RUN_SPEED ?= 4
run: install
	@mkdir -p out/run
	@$(BIN)/vehicle-sim --speed $(RUN_SPEED) --quiet & pid=$$!; \
	trap 'kill $$pid 2>/dev/null; wait $$pid 2>/dev/null' EXIT INT TERM; \
	if [ -t 0 ] && [ -t 1 ]; then \
	    $(BIN)/gcs tui missions/geocentric_circle_25m.toml --tlog out/run/tui.tlog; status=$$?; \
	else \
	echo "vehicle-sim running at $(RUN_SPEED)x (pid $$pid); flying missions/geocentric_circle_25m.toml"; \
	$(BIN)/gcs fly missions/geocentric_circle_25m.toml --tlog out/run/flight.tlog \
	    --summary-json out/run/summary.json --report out/run; status=$$?; \
	echo "plots and summary.md: out/run/   log: out/run/flight.tlog"; fi; exit $$status

reproduce: install
	$(BIN)/vehicle-sim reproduce --plots out/reproduce

test: install browser
	$(BIN)/python -m pytest -q

# The ground station as its users install it: `pip install .` (no extra: no simulator, sweeps
# or web face) into a fresh venv, then the tests of flightplan and gcs; those needing the
# simulator say so and are skipped, tests/test_install.py checks that no extra came along.
# The versions are .venv's (as constraints), so both venvs test the same libraries.
GCS_VENV := .venv-gcs
test-gcs: install
	rm -rf $(GCS_VENV)
	$(PYTHON) -m venv $(GCS_VENV)
	$(BIN)/python -m pip freeze --exclude-editable > $(GCS_VENV)/constraints.txt
	$(GCS_VENV)/bin/python -m pip install --quiet --upgrade pip
	$(GCS_VENV)/bin/python -m pip install --quiet -c $(GCS_VENV)/constraints.txt '.[test]'
	rm -rf build
	QT_BASE_INSTALL=1 $(GCS_VENV)/bin/python -m pytest -q -m "not loopback" \
	    tests/test_install.py tests/unit/flightplan tests/unit/gcs

# The documentation site (docs/, mkdocs.yml) into site/; warnings are errors, nothing fetched.
docs: install
	NO_MKDOCS_2_WARNING=1 $(BIN)/mkdocs build --strict --quiet

# Every benchmark runs (each exits 1 when a target is missed), writes its section of
# benchmarks/RESULTS.md, and the docs' figures (docs/benchmarks.md) are copied from there.
bench: install
	@status=0; for b in paper vehicle gcs tui sweep tune fleet links commands fuzz parsers signing failsafes mutation; do \
	    $(BIN)/python benchmarks/bench_$$b.py || status=1; done; \
	$(BIN)/python benchmarks/update_readme.py; exit $$status

lint: install
	$(BIN)/ruff check flightplan vehicle_sim gcs tests benchmarks
	$(BIN)/python benchmarks/update_readme.py --check

clean:
	rm -rf $(VENV) $(GCS_VENV) out .pytest_cache site build
