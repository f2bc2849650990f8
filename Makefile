# Developer and CI entry points of the mass_control package (GNU make).
#
#   make setup      create .venv/ and install requirements.txt (only when it changed), then build
#   make build      colcon build into .build/ (isolated install: .build/install/mass_control/...)
#   make test       ruff check + import contracts (.importlinter) + pytest (pytest's exit code,
#                   including 5 = no tests, fails it)
#   make demo       the main job: SIL of the three laws, recorded + evaluated into runs/demo/
#   make reproduce  regenerate docs/reproduction.md
#   make bench      closed-loop step benchmarks: the calm loop, what the sea and the sensors
#                   add per component, the hull loads and the sensor model per call
#   make clean      remove .build/ and numba's kernel caches (keeps the venv); make distclean
#                   removes .venv/ too

SHELL := bash
.SHELLFLAGS := -eu -o pipefail -c
.DEFAULT_GOAL := test
.DELETE_ON_ERROR:

ROOT := $(abspath $(dir $(lastword $(MAKEFILE_LIST))))
VENV := $(ROOT)/.venv
PY := $(VENV)/bin/python
PIP := $(VENV)/bin/pip
COLCON := $(VENV)/bin/colcon
RUFF := $(VENV)/bin/ruff
LINT_IMPORTS := $(VENV)/bin/lint-imports
STAMP := $(VENV)/.requirements-installed
BUILD_DIR := $(ROOT)/.build
WS := $(BUILD_DIR)/ws
PYTHON3 ?= python3

# Keep all ROS traffic of every target on this host.
export ROS_AUTOMATIC_DISCOVERY_RANGE := LOCALHOST
# An inherited bootstrap flag without its LD_LIBRARY_PATH breaks the ROS wheels' imports.
unexport _ROS_WHEELS_BOOTSTRAP_COMPLETE
# The venv's tools first (colcon runs setup.py with the interpreter it finds).
export PATH := $(VENV)/bin:$(PATH)

.PHONY: setup build test demo reproduce bench clean distclean

setup: $(STAMP) $(VENV)/COLCON_IGNORE
	$(MAKE) --no-print-directory build

$(PY):
	$(PYTHON3) -m venv $(VENV)

# Re-install only when requirements.txt is newer than the stamp (or the venv is new).
$(STAMP): $(ROOT)/requirements.txt | $(PY)
	$(PY) -m pip install --upgrade pip
	$(PIP) install -r $(ROOT)/requirements.txt
	touch $@

# Keep colcon from crawling the venv's share/ folders as packages (build notes, pitfall 6).
$(VENV)/COLCON_IGNORE: | $(PY)
	touch $@

# Rebuilt on every run (a few seconds): executables carry the venv path in their shebang.
build:
	@test -x $(COLCON) || { echo "error: $(COLCON) missing: run 'make setup'" >&2; exit 1; }
	mkdir -p $(WS)/src
	ln -sfn $(ROOT) $(WS)/src/mass_control
	cd $(WS) && $(COLCON) build \
	    --base-paths src \
	    --build-base $(BUILD_DIR)/build \
	    --install-base $(BUILD_DIR)/install

test: setup
	cd $(ROOT) && $(RUFF) check .
	cd $(ROOT) && $(LINT_IMPORTS) --no-cache
	cd $(ROOT) && $(PY) -m pytest -p no:cacheprovider

# The main job: the three laws through the ROS pipeline (lockstep), recorded and evaluated.
demo: setup
	rm -rf $(ROOT)/runs/demo
	cd $(ROOT) && $(PY) -m mass_control.sil --laws cst,st_tde,ast_tde --mode lockstep \
	    --duration 100 --out runs/demo

reproduce: setup
	cd $(ROOT) && $(PY) -m mass_control.reproduce

bench: setup
	cd $(ROOT) && $(PY) -m bench.closed_loop_step
	cd $(ROOT) && $(PY) -m bench.sea_loop_cost
	cd $(ROOT) && $(PY) -m bench.sampled_loads
	cd $(ROOT) && $(PY) -m bench.environment_loads
	cd $(ROOT) && $(PY) -m bench.sensor_step

clean:
	rm -rf $(BUILD_DIR)
	find $(ROOT)/mass_control $(ROOT)/mass_sim \( -name '*.nbi' -o -name '*.nbc' \) -delete

distclean: clean
	rm -rf $(VENV)
