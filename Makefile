# ARTEMIS — every entry point. `make demo` runs the system; `make test` checks it.
SHELL := /bin/bash
VENV := .venv
PY := $(VENV)/bin/python
ROBOTS ?= 3
SCENE ?=
MISSION ?= search
STAMP := $(VENV)/.setup-done

.PHONY: setup test lint format demo bench clean

setup: $(STAMP)

$(STAMP): pyproject.toml scripts/setup.sh scripts/apt-packages.txt
	bash scripts/setup.sh
	touch $(STAMP)

lint: setup
	$(VENV)/bin/ruff check .
	$(VENV)/bin/ruff format --check .
	$(VENV)/bin/mypy

format: setup
	$(VENV)/bin/ruff format .
	$(VENV)/bin/ruff check --fix .

test: lint
	bash scripts/ensure-postgres.sh
	$(VENV)/bin/pytest

demo: setup
	$(VENV)/bin/artemis-sim demo --robots $(ROBOTS) --mission $(MISSION) $(if $(SCENE),--scene $(SCENE))

bench: setup
	$(PY) bench/run.py

clean:
	rm -rf var bench-results test-artifacts .pytest_cache .mypy_cache .ruff_cache

# --- triage model (issue #3): every experiment, the shipped model, the report ----------------
.PHONY: train evaluate augment

# Reproducible across machines with AVX-512 whatever the CPU vendor: training/reproducible.py makes
# torch's MKL choose its GEMM kernels by ISA (reports/triage/REPRODUCIBILITY.md); model.json records
# what a build ran with (training.build_environment).
train: setup
	$(PY) -m artemis_triage.training train

evaluate: setup
	$(PY) -m artemis_triage.training evaluate

augment: setup
	$(PY) -m artemis_triage.training augment
