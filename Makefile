# FailAtlas: `make demo` sets everything up and runs the main job; `make test` runs lint and tests.
VENV ?= .venv
PY := $(VENV)/bin/python
DEMO_DIR ?= data/demo

.PHONY: setup demo test lint bench clean

$(VENV)/.installed: pyproject.toml
	python3 -m venv $(VENV)
	$(VENV)/bin/pip install -q --upgrade pip
	$(VENV)/bin/pip install -q -e '.[dev]'
	touch $@

setup: $(VENV)/.installed

demo: setup
	$(VENV)/bin/failatlas tasks check --seeds 2 --workers 2
	$(VENV)/bin/failatlas generate --out $(DEMO_DIR) --tasks pick_and_lift,stack_two_blocks,open_drawer,push_buttons_in_order --seeds 2 --workers 2
	$(VENV)/bin/failatlas ingest $(DEMO_DIR)
	$(VENV)/bin/failatlas stats $(DEMO_DIR)
	$(VENV)/bin/failatlas check $(DEMO_DIR)
	$(VENV)/bin/failatlas split $(DEMO_DIR) --name demo --heldout-tasks push_buttons_in_order --val-percent 55
	$(VENV)/bin/failatlas export $(DEMO_DIR) --format llava --split demo --out $(DEMO_DIR)-exports/llava --force

lint: setup
	$(VENV)/bin/ruff check .

test: setup
	$(VENV)/bin/ruff check .
	$(VENV)/bin/pytest

clean:
	rm -rf $(VENV) data build *.egg-info
