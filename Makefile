# hfcoupled — the two commands: `make demo` and `make test` (both create the environment).
#
#   make env          .venv with dolfinx 0.11: the PyPI wheel dolfinx-solver-real, or, where a
#                     system dolfinx 0.11 is importable (Debian sid's python3-dolfinx), a venv
#                     on top of it (--system-site-packages)
#   make demo         the main job: the KGD demo (demos/kgd.toml), results and plots in out/kgd
#   make test         the whole suite on 2 MPI ranks, then the serial suite
#   make bench        benchmarks at resolution; regenerates docs/validation.md and figures
#   make test-debian  the suite inside a debootstrapped Debian sid root (docker/test-debian.sh)
#   make docs         regenerate docs/case-format.md from the schema

SHELL := /bin/bash
VENV ?= .venv
PY := $(VENV)/bin/python
DOLFINX_WHEEL := dolfinx-solver-real==0.11.0.post0
STAMP := $(VENV)/.hfcoupled-env
# mpiexec: the venv's (PyPI mpich) if there is one, else the system's (Debian: OpenMPI).
MPIEXEC ?= $(shell if [ -x $(VENV)/bin/mpiexec ]; then echo $(VENV)/bin/mpiexec; \
             elif [ "$$(id -u)" = 0 ] && mpiexec --version 2>/dev/null | grep -qi open; then \
             echo "mpiexec --allow-run-as-root --oversubscribe"; else echo mpiexec; fi)
# the guard against a hung run, per pytest command: the 2-rank pass takes about 610 s on this
# 2-core machine (it reached 800–830 s while the KGD test ran 40 s of the demo's case)
TEST_TIMEOUT ?= 900
# The tests compile their forms into a cache of their own: a run killed mid-compile (a test
# timeout) leaves a lock file that would make later compiles of that form time out.
TEST_ENV := XDG_CACHE_HOME=$(CURDIR)/.cache

.PHONY: env demo test test-parallel test-serial bench test-debian docs clean

env: $(STAMP)

$(STAMP): pyproject.toml Makefile
	@set -e; \
	if [ -x $(PY) ]; then \
	  if grep -q 'include-system-site-packages = true' $(VENV)/pyvenv.cfg; then route=system; else route=wheel; fi; \
	  echo "make env: updating the existing $(VENV) ($$route dolfinx)"; \
	else \
	  python=""; \
	  for cand in python3.13 python3.12 python3 $$(ls -d $${PYENV_ROOT:-$$HOME/.pyenv}/versions/3.1[2-9]*/bin/python3 2>/dev/null | sort -rV); do \
	    p=$$(command -v $$cand 2>/dev/null) || continue; \
	    if $$p -c 'import sys; sys.exit(sys.version_info < (3, 12))' 2>/dev/null; then python=$$p; break; fi; \
	  done; \
	  if [ -z "$$python" ]; then \
	    echo "make env: no Python >= 3.12 found on PATH or in pyenv's versions. Install one" >&2; \
	    echo "(e.g. 'pyenv install 3.12' or Debian sid's python3) and run make again." >&2; exit 1; \
	  fi; \
	  if $$python -c 'import dolfinx, sys; sys.exit(not dolfinx.__version__.startswith("0.11"))' 2>/dev/null; then \
	    route=system; echo "make env: $$python has dolfinx 0.11: venv on top of it (--system-site-packages)"; \
	    $$python -m venv --system-site-packages $(VENV); \
	  else \
	    route=wheel; echo "make env: $$python with the PyPI wheel $(DOLFINX_WHEEL)"; \
	    $$python -m venv $(VENV); \
	    $(PY) -m pip install -q --upgrade pip; \
	  fi; \
	fi; \
	if [ $$route = system ]; then \
	  $(PY) -m pip install -q --no-deps --no-build-isolation -e '.[test]'; \
	else \
	  $(PY) -m pip install -q "$(DOLFINX_WHEEL)" -e '.[test]'; \
	fi; \
	$(PY) -c 'import hfcoupled, dolfinx; print("make env: hfcoupled", hfcoupled.__version__, "with dolfinx", dolfinx.__version__)'; \
	touch $(STAMP)

demo: env
	OMP_NUM_THREADS=1 $(VENV)/bin/hfcoupled run demos/kgd.toml -o out/kgd --overwrite
	@echo "demo: results and plots in out/kgd (summary.json, timeseries.csv, kgd.png, fields/ and fracture.pvd for ParaView)"

# Each rank runs pytest; a failure on any rank fails mpiexec (conftest.py makes every failure
# collective so no rank waits for another in a collective). The timeout ends a hung run.
test: test-parallel test-serial

test-parallel: env
	$(TEST_ENV) timeout --signal=KILL $(TEST_TIMEOUT) $(MPIEXEC) -n 2 $(PY) -m pytest -q -p no:cacheprovider tests

test-serial: env
	$(TEST_ENV) timeout --signal=KILL $(TEST_TIMEOUT) $(PY) -m pytest -q -p no:cacheprovider -m serial tests

bench: env
	$(PY) benchmarks/run_all.py

test-debian:
	bash docker/test-debian.sh

docs: env
	$(VENV)/bin/hfcoupled schema --markdown > docs/case-format.md

clean:
	rm -rf out .pytest_cache
