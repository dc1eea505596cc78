# auv-dock: every target sets up .venv/ first (scripts/bootstrap.sh; a no-op when up to date).
ROOT := $(patsubst %/,%,$(dir $(abspath $(lastword $(MAKEFILE_LIST)))))
VENV := $(ROOT)/.venv
PYTHON := $(VENV)/bin/python
PYTEST_ARGS ?=
# pytest-xdist workers for `make test` (auto: one per core; 0 runs in this process). Each test file
# runs whole on one worker (--dist loadfile), so a module's built solvers are built once.
PYTEST_WORKERS ?= auto
# Set by .ci/run: file that receives pytest's exit status (make itself only reports 0 or 2).
PYTEST_STATUS_FILE ?=

# Set by a parent ROS-wheels python, this would stop the venv's python from setting LD_LIBRARY_PATH.
unexport _ROS_WHEELS_BOOTSTRAP_COMPLETE

.PHONY: bootstrap demo test lint clean

bootstrap:
	@bash "$(ROOT)/scripts/bootstrap.sh"

demo: bootstrap
	@mkdir -p "$(ROOT)/out"
	cd "$(ROOT)" && "$(VENV)/bin/auv-dock" demo --scenario s5 --out out/demo

test: bootstrap
	@cd "$(ROOT)" && rc=0 && "$(PYTHON)" -m pytest -n $(PYTEST_WORKERS) --dist loadfile $(PYTEST_ARGS) || rc=$$?; \
	if [ -n "$(PYTEST_STATUS_FILE)" ]; then echo "$$rc" > "$(PYTEST_STATUS_FILE)"; fi; \
	exit $$rc

# ruff (lint, then the formatter's check) and mypy, settings in pyproject.toml; every check runs,
# the target fails if any of them failed.
lint: bootstrap
	@cd "$(ROOT)" && rc=0; \
	"$(VENV)/bin/ruff" check . || rc=1; \
	"$(VENV)/bin/ruff" format --check . || rc=1; \
	"$(VENV)/bin/mypy" || rc=1; \
	exit $$rc

clean:
	rm -rf "$(ROOT)/.venv" "$(ROOT)/build" "$(ROOT)/out"
