# The README's two commands. `make run` starts the app (the built-in simulated gyro array unless
# PORT=/dev/ttyXXX is given); `make test` sets everything up and runs the suite under Xvfb.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
PORT ?=
ARGS ?=

.PHONY: run test lint bench syslibs clean

$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install -q --upgrade pip
	$(BIN)/python -m pip install -q -e '.[test]'
	touch $(STAMP)

syslibs:
	@bash scripts/ensure-system-libs.sh

run: $(STAMP) syslibs
	@if [ -z "$$DISPLAY" ] && [ -z "$$WAYLAND_DISPLAY" ]; then \
	  echo "error: make run needs a display (DISPLAY is unset). Headless check:"; \
	  echo "  xvfb-run -a make run ARGS='--quit-after 10 --screenshot /tmp/vgyro.png'"; exit 2; fi
	$(BIN)/vgyro gui $(if $(PORT),--port $(PORT),--demo) $(ARGS)

test: $(STAMP) syslibs
	xvfb-run -a -s "-screen 0 1600x1200x24" $(BIN)/python -m pytest -q -p no:cacheprovider
	$(BIN)/mypy
	$(BIN)/ruff check vgyro_gui tests scripts
	$(BIN)/ruff format --check vgyro_gui tests scripts

lint: $(STAMP)
	$(BIN)/mypy
	$(BIN)/ruff check vgyro_gui tests scripts
	$(BIN)/ruff format --check vgyro_gui tests scripts

bench: $(STAMP) syslibs
	for b in tests/benchmarks/bench_*.py; do xvfb-run -a $(BIN)/python $$b || exit 1; done

clean:
	rm -rf $(VENV) build dist .pytest_cache .ruff_cache .mypy_cache
