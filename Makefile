# The two quick-start commands: `make demo` and `make test`. Both set everything up.
PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed
BASE   := $(VENV)/.installed-base
FUZZ_SECONDS ?= 60

.PHONY: demo test check lint bench setup driver test-tools fuzz gpu-suite docs clean

# The demos need the package and its video extra only (MP4s; GIFs without it); the tests
# install the rest (Ray, Playwright, pdoc, mypy, ...).
demo: $(BASE) driver
	$(PY) -m glslkit demo -o out
	@echo "pictures are in $(CURDIR)/out"

test: $(STAMP) driver test-tools
	GLSLKIT_REQUIRE_GL=1 $(PY) -m pytest -q

# The fast tier while you work (under a minute on 2 cores): every test not marked slow, two
# processes. `make test` still runs everything.
check: $(STAMP) driver
	GLSLKIT_REQUIRE_GL=1 $(PY) -m pytest -q -m "not slow" -n 2

lint: $(STAMP)
	$(VENV)/bin/ruff check --extend-select RUF100 src tests examples tools
	$(VENV)/bin/ruff format --check src tests examples tools
	$(VENV)/bin/mypy

bench: $(STAMP) driver
	$(PY) -m glslkit bench --timeout 0

setup: $(STAMP) driver

driver:
	@bash tools/ensure-driver.sh

test-tools:
	@bash tools/ensure-test-tools.sh

# Coverage-guided fuzzing of everything that reads user input (atheris), FUZZ_SECONDS each;
# the bounded property tests of the same code run in `make test`.
fuzz: $(STAMP)
	$(PY) -m pip install -q atheris
	cd tools/fuzz && for h in fuzz_*.py; do echo "== $$h"; \
	  ../../$(PY) $$h -max_total_time=$(FUZZ_SECONDS) -rss_limit_mb=4096 || exit 1; done

# The whole suite on the NVIDIA device machine: see tools/gpu-suite.sh (run it there).
gpu-suite:
	bash tools/gpu-suite.sh

# The API reference (pdoc; any warning fails), with the recipes of docs/recipes.md.
docs: $(STAMP)
	$(PY) tools/build_docs.py build/docs

$(BASE): pyproject.toml
	@bash tools/ensure-driver.sh
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install -q --upgrade pip
	$(PY) -m pip install -q -e '.[video]'
	@touch $(BASE)

$(STAMP): $(BASE)
	$(PY) -m pip install -q -e '.[test]'
	@touch $(STAMP)

clean:
	rm -rf $(VENV) out build src/*.egg-info .pytest_cache
