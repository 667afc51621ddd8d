# FailAtlas: `make demo` sets everything up and runs the main job; `make test` runs lint and tests.
VENV ?= .venv
PY := $(VENV)/bin/python
DEMO_DIR ?= data/demo

.PHONY: setup demo test lint bench clean

$(VENV)/.installed: pyproject.toml
	python3 -m venv $(VENV)
	$(VENV)/bin/pip install -q --upgrade pip
	$(VENV)/bin/pip install -q torch==2.13.0
	$(VENV)/bin/pip install -q -e '.[dev,models]'
	touch $@

setup: $(VENV)/.installed

demo: setup
	$(VENV)/bin/failatlas demo --out $(DEMO_DIR)

lint: setup
	$(VENV)/bin/ruff check .

test: setup
	$(VENV)/bin/ruff check .
	$(VENV)/bin/pytest

clean:
	rm -rf $(VENV) data build *.egg-info
