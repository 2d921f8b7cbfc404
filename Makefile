# Every target bootstraps the local virtual environment (.venv) itself: on a fresh clone,
# `make test` and `make run` need nothing but python3 (>= 3.11) and a C compiler.
PYTHON ?= python3
VENV   ?= .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed-stamp
CC     ?= gcc
OUT    ?= results

.PHONY: setup generate build test run compare verify sil check-embedded check-generated bench lint clean

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --disable-pip-version-check -e ".[test,lint]"
	touch $(STAMP)

setup: $(STAMP)

generate: $(STAMP)
	$(PY) -m codegen.generate

build: $(STAMP)
	$(PY) -m codegen.build --cc "$(CC)"

test: build
	$(PY) -m pytest

# The main job: the paper's nominal closed-loop scenario (Section 4), figures and metrics.
run: build
	$(PY) -m runtime run --scenario nominal --out $(OUT)/nominal

# All three scenarios and the report beside the paper's numbers.
compare: build
	$(PY) -m runtime compare --out $(OUT)/compare

# Theorem 1's conditions for the paper's two NESO groups: report and figures in $(OUT)/verify/.
verify: $(STAMP)
	$(PY) -m runtime verify --paper --report $(OUT)/verify

# The C-only software-in-the-loop run of the nominal scenario (runtime/harness/sil.c).
sil: $(STAMP)
	$(PY) -m runtime.harness_tools sil --out $(OUT)/sil

# Embedded-quality gates of the wrapper and the generated code (strict builds, no heap/stdio,
# stack bound, sanitizers, SIL = Python bit for bit, fault handling, parameter refusal).
check-embedded: $(STAMP)
	$(PY) -m runtime.harness_tools stack
	$(PY) -m pytest -q tests/test_fsw.py

check-generated: $(STAMP)
	@tmp=$$(mktemp -d) && $(PY) -m codegen.generate --out $$tmp >/dev/null && \
	if diff -r generated $$tmp; then echo "generated/ is up to date"; rm -rf $$tmp; \
	else echo "generated/ is stale: run make generate and commit it"; rm -rf $$tmp; exit 1; fi

bench: build
	$(PY) -m runtime.bench

lint: $(STAMP)
	$(VENV)/bin/ruff check model codegen runtime tests
	$(VENV)/bin/mypy

clean:
	rm -rf build $(OUT) .pytest_cache .mypy_cache .ruff_cache
