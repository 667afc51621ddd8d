# FailAtlas: `make demo` sets everything up and runs the main job; `make test` runs lint and tests.
VENV ?= .venv
PY := $(VENV)/bin/python
DEMO_DIR ?= data/demo

.PHONY: setup browser demo test lint bench clean

$(VENV)/.installed: pyproject.toml
	python3 -m venv $(VENV)
	$(VENV)/bin/pip install -q --upgrade pip
	$(VENV)/bin/pip install -q torch==2.13.0
	$(VENV)/bin/pip install -q -e '.[dev,models]'
	touch $@

setup: $(VENV)/.installed

# Headless Chromium for the explorer's end-to-end tests (Debian's package; playwright's own download fails offline).
browser:
	@command -v chromium >/dev/null 2>&1 || { \
	  if [ "$$(id -u)" = 0 ]; then apt-get update -qq && apt-get install -y -qq chromium; \
	  else echo "make: chromium is missing: run 'sudo apt-get install -y chromium' for the browser tests" >&2; fi; }

demo: setup
	$(VENV)/bin/failatlas demo --out $(DEMO_DIR)

lint: setup
	$(VENV)/bin/ruff check .

test: setup browser
	$(VENV)/bin/ruff check .
	$(VENV)/bin/pytest

clean:
	rm -rf $(VENV) data build *.egg-info
