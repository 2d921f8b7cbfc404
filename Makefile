# Every target bootstraps the local virtual environment (.venv) itself: on a fresh clone,
# `make test` and `make run` need nothing but python3 (>= 3.11) and a C compiler. `make run` and the
# other results targets install the runtime dependencies only; `make test`, `make lint` and
# `make docs` add their own extras.
PYTHON ?= python3
VENV   ?= .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed-stamp
STAMP_TEST := $(VENV)/.installed-test
STAMP_LINT := $(VENV)/.installed-lint
STAMP_DOCS := $(VENV)/.installed-docs
STAMP_FMU  := $(VENV)/.installed-fmu
PIP    := $(PY) -m pip install --quiet --disable-pip-version-check
# make's own default CC is "cc"; replace only that default, so that `make CC=clang` (or CC in the
# environment) is honoured and a plain `make` uses gcc.
ifeq ($(origin CC),default)
CC := gcc
endif
OUT    ?= results

.PHONY: cppcheck evidence misra-generated setup docs inventories results generate build test test-slow test-page embedded-gates run compare realisation campaign clearance verify pil scale sil golden fuzz check-embedded check-generated bench lint clean clean-results notebooks fmu

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(PIP) -e .
	touch $(STAMP)

$(STAMP_TEST): $(STAMP)
	$(PIP) -e ".[test,jsbsim,fmu]"
	touch $(STAMP_TEST)

$(STAMP_LINT): $(STAMP)
	$(PIP) -e ".[lint]"
	touch $(STAMP_LINT)

$(STAMP_FMU): $(STAMP)
	$(PIP) -e ".[fmu]"
	touch $(STAMP_FMU)

$(STAMP_DOCS): $(STAMP)
	$(PIP) -e ".[docs]"
	touch $(STAMP_DOCS)

setup: $(STAMP)

build: $(STAMP)
	$(PY) -m codegen.build --cc "$(CC)"

# worksteal: a worker that runs out of tests takes some of the other's (the long ones come last);
# the docs extra too: a test builds the Python API page and checks its links to the other projects' docs
test: build $(STAMP_TEST) $(STAMP_DOCS)
	$(PY) -m pytest -n auto --dist worksteal -m "not slow" --durations=30

# What is slower than the suite should be: the wheel, installed alone, and every example against it;
# the results page in its quick form (without processor in the loop and the benchmarks). On every
# core, a file's tests on one worker (the wheel's environment is built once).
test-slow: build $(STAMP_TEST)
	$(PY) -m pytest -m "slow and not page" -n auto --dist loadfile --durations=15

# The results page in its quick form, in three parts at once (tests/runtime/tools/test_results_page_*.py):
# every section from real runs, minutes on 2 cores; before a change to a section lands.
test-page: build $(STAMP_TEST)
	$(PY) -m pytest -m page -n auto --dist loadfile --durations=5

# The main job: the paper's nominal closed-loop scenario (Section 4), figures and metrics.
run: build
	$(PY) -m runtime run --scenario nominal --out $(OUT)/nominal

# Each discrete realisation of the controller against the continuous-time reference (T = 0.02, 0.01, 0.005 s).
realisation: build
	$(PY) -m runtime realisation --out $(OUT)/realisation

# The standard Monte Carlo campaign, 1,000 runs per controller on every core: table, report, worst runs.
campaign: build
	$(PY) -m runtime campaign standard --out $(OUT)/campaign

# Clearance of the standard spec: the worst case (3 trials of 300 runs, from the campaign's worst
# runs), the 6 x 6 flight envelope, the margins at the paper's two flight conditions, the tuning.
clearance: campaign
	$(PY) -m runtime worst-case standard --budget 300 --trials 3 --campaign $(OUT)/campaign --out $(OUT)/clearance/worst-case
	$(PY) -m runtime envelope --altitude 30000:55000:6 --speed 3000:7000:6 --out $(OUT)/clearance/envelope
	$(PY) -m runtime margins --out $(OUT)/clearance/margins
	$(PY) -m runtime tune standard --runs 500 --candidates 16 --out $(OUT)/clearance/tune

# All three scenarios and the report beside the paper's numbers.
compare: build
	$(PY) -m runtime compare --out $(OUT)/compare

# Theorem 1's conditions for the paper's two NESO groups: report and figures in $(OUT)/verify/.
verify: $(STAMP)
	$(PY) -m runtime verify --paper --report $(OUT)/verify

# Campaigns at scale: 100,000 runs of standard locally and on a Dask LocalCluster, each process's peak
# memory: the docs' scale page (about 5 minutes on 2 cores).
scale: build
	$(PY) -m runtime.tools.scale --out docs/scale.md

# Processor in the loop: the controller on emulated Cortex-M7 (double) and Cortex-M4F (float) boards,
# against the host (needs the Debian packages gcc-arm-none-eabi, picolibc-arm-none-eabi, qemu-system-arm).
pil: $(STAMP)
	$(PY) -m runtime.embedded.pil --out $(OUT)/pil

# The C-only software-in-the-loop run of the nominal scenario (runtime/embedded/c/sil.c).
sil: $(STAMP)
	$(PY) -m runtime.embedded.gates sil --out $(OUT)/sil

# The controller and the plant as FMI 2.0 co-simulation FMUs (docs/howto/fmu.md): build/fmu/hgv_controller.fmu
# and build/fmu/hgv_plant.fmu, each with its linux64 binary and its C sources.
fmu: $(STAMP_FMU)
	$(PY) -m runtime.embedded.fmu_build --out build/fmu

# Embedded-quality gates of the wrapper and the generated code (strict builds, no heap/stdio,
# stack bound, sanitizers, SIL = Python bit for bit, fault handling, parameter refusal).
# (needs clang and cppcheck from the system packages: apt-get install clang cppcheck)
FUZZ_SECONDS ?= 60
check-embedded: embedded-gates $(STAMP_TEST)
	$(PY) -m pytest -q -n auto tests/runtime/embedded

# The gates alone (the harness tests run in `make test` and `make test-slow` too, where clang is
# installed: the stack and single-precision gates among the slow ones).
embedded-gates: $(STAMP)
	$(PY) -m runtime.embedded.gates stack
	$(PY) -m runtime.embedded.gates float
	$(MAKE) cppcheck fuzz

# The reviewer's evidence: line and branch coverage of the wrapper and the generated C under the
# golden replay, the fault script and the fuzz corpus (make fuzz's), and the MISRA C:2012 reports
# (docs/evidence/evidence.md, which the embedding page includes); the generated code's MISRA report
# is the committed one, checked to be today's (make misra-generated writes it again, a few minutes).
evidence: $(STAMP)
	$(PY) -m runtime.embedded.evidence --out docs/evidence --corpus build/fuzz-corpus

misra-generated: $(STAMP)
	$(PY) -m runtime.embedded.evidence misra-generated

# cppcheck's static analysis of the wrapper, warnings as errors.
cppcheck:
	cppcheck --error-exitcode=1 --enable=warning,portability,performance --std=c99 --inline-suppr \
	    --suppress=missingIncludeSystem -Igenerated -Iruntime/embedded/c runtime/embedded/c/hgv_fsw.c

# libFuzzer on hgv_fsw_step with AddressSanitizer and UndefinedBehaviorSanitizer, bounded in time
# (built with clang through codegen/build.py).
fuzz: $(STAMP)
	$(PY) -m runtime.embedded.gates fuzz --seconds $(FUZZ_SECONDS) --out build

# Regenerate everything under generated/ into a temporary folder (the golden vectors from the
# nominal case) and compare byte for byte.
check-generated: $(STAMP)
	@tmp=$$(mktemp -d) && $(PY) -m codegen.generate --out $$tmp >/dev/null && \
	$(PY) -m runtime.embedded.gates case nominal --out $$tmp/nominal_case.txt && \
	$(PY) -m codegen.golden --case $$tmp/nominal_case.txt --src $$tmp --out $$tmp/golden_nominal.txt >/dev/null && ok=1 && \
	$(PY) -m codegen.jsbsim --out $$tmp/jsbsim >/dev/null && \
	for f in hgv.c hgv.h hgv_layout.h MANIFEST.json golden_nominal.txt jsbsim/b1/b1.xml; do cmp -s generated/$$f $$tmp/$$f || { echo "generated/$$f differs"; ok=0; }; done; \
	rm -rf $$tmp; if [ $$ok = 1 ]; then echo "generated/ is up to date"; else echo "generated/ is stale: run make generate and commit it"; exit 1; fi

# generated/: the C, its header, the layout header, the manifest, the golden vectors and B1's
# JSBSim aircraft.
generate: $(STAMP)
	$(PY) -m codegen.generate
	$(PY) -m codegen.jsbsim
	$(PY) -m runtime.embedded.gates case nominal --out build/nominal_case.txt
	$(PY) -m codegen.golden --case build/nominal_case.txt

# Only the golden vectors of the nominal run's controller steps.
golden: $(STAMP)
	$(PY) -m runtime.embedded.gates case nominal --out build/nominal_case.txt
	$(PY) -m codegen.golden --case build/nominal_case.txt

# The documentation site from docs/ (the reference pages generated from the code first), warnings as errors.
docs: $(STAMP_DOCS)
	$(PY) -m runtime.tools.docs_pages --out docs/_generated
	$(VENV)/bin/sphinx-build -W --keep-going -q -b html docs build/docs
	@echo "site in build/docs/index.html"

# The intersphinx inventory of the CasADi objects the docs name (CasADi publishes none; committed, as the
# numpy, pandas, matplotlib and Python ones copied beside it: docs/_inventories/SOURCES.toml).
inventories: $(STAMP)
	$(PY) -m runtime.tools.inventories --out docs/_inventories

# The results page of the docs from real runs on this machine (about 15 minutes on 2 cores), the README's figure,
# and the recipe page "your vehicle differs" from its commands' real output (about 2 minutes).
results: build
	$(PY) -m runtime.tools.results --out docs/results.md
	$(PY) -m runtime.tools.recipe --page docs/howto/your-vehicle.md

# The gallery's notebooks run top to bottom and saved with their outputs (the site shows them; about 1 minute).
notebooks: build $(STAMP_TEST)
	$(PY) -m runtime.tools.notebooks

# Benchmarks, each figure beside its aim; BASELINE: the git revision whose whole-run call is timed beside today's.
BASELINE ?= b60397d
bench: build
	$(PY) -m runtime.tools.bench --baseline $(BASELINE)

lint: $(STAMP_LINT)
	$(VENV)/bin/ruff check model codegen runtime tests examples
	$(VENV)/bin/mypy

# The build and the tools' caches; results/ (what every command writes by default) is kept.
clean:
	rm -rf build .pytest_cache .mypy_cache .ruff_cache

# The results the commands wrote into $(OUT) as well.
clean-results:
	rm -rf $(OUT)
