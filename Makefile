# The two quick-start commands: `make demo` and `make test`. Both set everything up.
PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed

.PHONY: demo test lint bench setup driver clean

demo: $(STAMP) driver
	$(PY) -m glslkit demo -o out
	@echo "pictures are in $(CURDIR)/out"

test: $(STAMP) driver
	GLSLKIT_REQUIRE_GL=1 $(PY) -m pytest -q

lint: $(STAMP)
	$(VENV)/bin/ruff check src tests examples
	$(VENV)/bin/ruff format --check src tests examples

bench: $(STAMP) driver
	$(PY) -m glslkit bench

setup: $(STAMP) driver

driver:
	@bash tools/ensure-driver.sh

$(STAMP): pyproject.toml
	@bash tools/ensure-driver.sh
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install -q --upgrade pip
	$(PY) -m pip install -q -e '.[test]'
	@touch $(STAMP)

clean:
	rm -rf $(VENV) out build src/*.egg-info .pytest_cache
