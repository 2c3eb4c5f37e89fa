# softwave-cad: `make run` builds the default design into output/, `make test` runs the tests,
# `make lint` checks the import layers, lint and types.
PYTHON ?= python3
VENV   ?= .venv
BIN    := $(VENV)/bin
DESIGN ?= templates/precurved.toml
OUT    ?= output

.PHONY: setup run test lint check bench clean

$(BIN)/softwave-cad: pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/pip install --quiet --upgrade pip
	$(BIN)/pip install --quiet -e '.[test]'
	touch $@

setup: $(BIN)/softwave-cad

run: setup
	$(BIN)/softwave-cad build $(DESIGN) -o $(OUT)

check: setup
	$(BIN)/softwave-cad check $(DESIGN)

test: setup
	$(BIN)/python -m pytest -q

lint: setup
	$(BIN)/lint-imports --no-cache --no-logo
	$(BIN)/ruff check softwave_cad tests
	$(BIN)/mypy softwave_cad

bench: setup
	$(BIN)/softwave-cad bench -o $(OUT)/bench

clean:
	rm -rf $(OUT)/* build *.egg-info
