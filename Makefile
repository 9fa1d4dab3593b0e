# mld_nav: every target creates .venv from scratch on first use (Python 3.11 or 3.12, pip, gcc).
# The environment below keeps DDS on this machine (shared memory only), as the tests do.
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed
RESULTS ?= results

export FASTRTPS_DEFAULT_PROFILES_FILE := $(CURDIR)/config/dds/fastdds_shm_only.xml
export RMW_IMPLEMENTATION := rmw_fastrtps_cpp
export PYTHONPATH := $(CURDIR)
export MPLBACKEND := Agg

.PHONY: venv demo test bench clean contact-sheet benchmark

$(STAMP): requirements.txt setup.py
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -r requirements.txt
	touch $(STAMP)

venv: $(STAMP)

## The closed-loop demo in the simulated world (metrics, bag and picture in results/).
demo: $(STAMP)
	$(PY) -m mld_nav.cli demo --out $(RESULTS)/demo

## The test suite (what .ci/run runs).
test: $(STAMP)
	$(PY) -m pytest -q test

## Speed and memory figures against the budgets in docs/design.md.
bench: $(STAMP)
	$(PY) benchmarks/bench_sim.py
	$(PY) benchmarks/bench_mld_step.py --steps 1500 --repeat 3
	$(PY) benchmarks/bench_ros_latency.py --seconds 10
	$(PY) benchmarks/bench_sampling.py --seeds 3
	$(PY) benchmarks/bench_replay.py --scans 10000,50000 --mld-scans 3000
	$(PY) benchmarks/bench_protocol.py --seeds 3

## The 20 environments drawn on one sheet.
contact-sheet: $(STAMP)
	$(PY) -m mld_nav.cli contact-sheet --out $(RESULTS)/scenarios

## The default benchmark (docs/benchmark.md for the paper's protocol and the comparison).
benchmark: $(STAMP)
	$(PY) -m mld_nav.cli benchmark --out $(RESULTS)/benchmark

## Remove the venv and the colcon and pytest outputs.
clean:
	rm -rf $(VENV) build install log .pytest_cache
