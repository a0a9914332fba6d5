# Two commands for a fresh machine: `make demo` and `make test`.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin

.PHONY: demo test fuzz bench clean

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip

$(VENV)/.core: $(BIN)/python pyproject.toml
	$(BIN)/python -m pip install --quiet -e ".[viz]"
	touch $@

$(VENV)/.dev: $(BIN)/python pyproject.toml
	$(BIN)/python -m pip install --quiet -e ".[dev,viz]"
	touch $@ $(VENV)/.core

demo: $(VENV)/.core
	$(BIN)/mantis warmup
	$(BIN)/mantis demo

# the kernel families compile first, one process per core (the suite itself runs in one process)
test: $(VENV)/.dev
	$(BIN)/mantis warmup
	$(BIN)/python -m pytest src tests -q

# the fuzzing suite at full size (10⁴ URDF mutations, 10⁴ API calls; `make test` runs a slice);
# MANTIS_FUZZ_SEED=<int> and MANTIS_FUZZ_CASES=<n> override the seed and the case count
fuzz: $(VENV)/.dev
	MANTIS_FUZZ=full $(BIN)/python -m pytest tests/fuzz -q -s -m fuzz -p no:cacheprovider

bench: $(VENV)/.dev
	for f in bench/[a-z]*.py; do echo "== $$f"; $(BIN)/python $$f || exit 1; done

clean:
	rm -rf $(VENV) demo-output .pytest_cache .import_linter_cache
	find src -path '*/__pycache__/*' \( -name '*.nbi' -o -name '*.nbc' \) -delete
