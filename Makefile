# Two commands set everything up on a fresh machine: `make play` and `make test`.
PYTHON ?= $(shell command -v python3.11 || command -v python3)
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed
HEADLESS := SDL_VIDEODRIVER=offscreen PYOPENGL_PLATFORM=egl SDL_AUDIODRIVER=dummy

.PHONY: play test lint bench assets setup

setup: $(STAMP)

$(STAMP): pyproject.toml tools/system_deps.sh
	@bash tools/system_deps.sh
	@test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install -q --upgrade pip
	$(PY) -m pip install -q -e '.[test]'
	@touch $(STAMP)

play: $(STAMP)
	$(PY) run_game.py $(ARGS)

test: $(STAMP)
	$(HEADLESS) $(PY) -m pytest -q

lint: $(STAMP)
	$(PY) -m ruff check .

bench: $(STAMP)
	$(HEADLESS) $(PY) run_game.py bench --quick --out out/bench
