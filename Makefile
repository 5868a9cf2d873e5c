# rl_nav: `make demo` (train + evaluate) and `make test`; both set up what is missing first.
SHELL := /bin/bash
.SHELLFLAGS := -eo pipefail -c
.DEFAULT_GOAL := help

PYTHON ?= python3.11
VENV := .venv
DEPS_STAMP := $(VENV)/.rl_nav-deps
BUILD_STAMP := ros_ws/install/.rl_nav-build
SRC_FILES := $(shell find src -type f -not -path '*/__pycache__/*' -not -name '*.pyc' 2>/dev/null)
ENV := source env.sh &&
PYTEST_ARGS ?=

.PHONY: help setup build test lint demo conformance robustness leave-one-out fetch-reach bench-sim bench-learn bench-skill bench-scale fuzz soak chaos study clean distclean

help:
	@echo "make demo   - set up, train SAC through the ROS nodes, evaluate (runs/<name>/)"
	@echo "make test   - set up, lint, run the test suite"
	@echo "make setup  - virtualenv with ROS 2 Jazzy wheels + colcon build (idempotent)"
	@echo "make conformance SIM=\"<command>\" - check a simulator against docs/CONTRACT.md"
	@echo "               (SIM_NS=<robot namespace>, SIM_REQUIRE=reset,goal_pose,contact,clock,"
	@echo "                SIM_SYNC=latest for sources whose scan and odom stamps differ;"
	@echo "                without SIM: both rl_nav_sim simulators)"
	@echo "make robustness RUN=runs/demo - success at each level of sensor noise, delay and"
	@echo "               dynamics, both simulators (ROBUST_ARGS=\"--episodes 20 --jobs 2\")"
	@echo "make leave-one-out - train on the mix less each family in turn, table of the left-out"
	@echo "               family's success (LOO_ARGS=\"--families maze,crowd --seed 1\")"
	@echo "make bench-sim - simulator throughput figures (one JSON line)"
	@echo "make bench-learn - learner figures vs stable-baselines3 (one JSON line)"
	@echo "make fetch-reach - FetchReach (MuJoCo): rl_nav's SAC/TD3/DDPG + HER against SB3's,"
	@echo "               3 seeds, 20,000 steps (FETCH_ARGS=\"--sides ours --her both\")"
	@echo "make bench-skill - wall seconds to 80/90/95 % success: rl_nav via ROS vs SB3 SAC"
	@echo "make bench-scale - 1..3 actor hosts and a learner host (network namespaces; root)"
	@echo "make fuzz   - hostile messages to every node input (REPEAT=20); runs/fuzz/fuzz_report.json"
	@echo "make soak   - train for MINUTES=60 sampling memory, CPU, rates, losses; runs/soak/"
	@echo "make chaos  - kill and restart a random process CYCLES=20 times; runs/chaos/"
	@echo "make study  - every algorithm +-HER, dense/sparse, tuned by Optuna (STUDY=quick|standard|full)"
	@echo "make clean  - remove the colcon build; distclean also removes $(VENV)"

setup: $(BUILD_STAMP)

$(DEPS_STAMP): requirements.txt constraints.txt scripts/setup_venv.sh scripts/fix_cmake_include_paths.py scripts/setup_browser.sh
	scripts/setup_venv.sh $(PYTHON) $(VENV)
	scripts/setup_browser.sh
	touch $@

$(BUILD_STAMP): $(DEPS_STAMP) $(SRC_FILES)
	$(ENV) scripts/build_workspace.sh
	touch $@

build: $(BUILD_STAMP)

lint: $(DEPS_STAMP)
	$(ENV) python -m flake8 src tests scripts benchmarks

test: setup lint
	$(ENV) scripts/run_tests.sh $(PYTEST_ARGS)

DEMO_ARGS ?=
demo: setup
	$(ENV) ros_ws/install/rl_nav_tools/lib/rl_nav_tools/demo $(DEMO_ARGS)

SIM ?=
SIM_NS ?=
SIM_REQUIRE ?=
SIM_SYNC ?=
conformance: setup
	$(ENV) RL_NAV_CONFORMANCE_SIM='$(SIM)' RL_NAV_CONFORMANCE_NS='$(SIM_NS)' \
	  RL_NAV_CONFORMANCE_REQUIRE='$(SIM_REQUIRE)' RL_NAV_CONFORMANCE_SYNC='$(SIM_SYNC)' \
	  scripts/run_tests.sh tests/conformance/test_contract.py -v $(PYTEST_ARGS)

RUN ?= runs/demo
ROBUST_ARGS ?= --jobs 2
robustness: setup
	$(ENV) ros_ws/install/rl_nav_tools/lib/rl_nav_tools/robustness $(RUN) $(ROBUST_ARGS)

LOO_ARGS ?=
leave-one-out: setup
	$(ENV) python benchmarks/leave_one_out.py $(LOO_ARGS)

FETCH_ARGS ?=
fetch-reach: setup
	$(ENV) python benchmarks/fetch_reach.py $(FETCH_ARGS)

bench-sim: setup
	$(ENV) python benchmarks/bench_sim.py

bench-learn: setup
	$(ENV) python benchmarks/bench_learn.py $(BENCH_ARGS)

bench-skill: setup
	$(ENV) python benchmarks/time_to_skill.py $(BENCH_ARGS)

bench-scale: setup
	$(ENV) ros_ws/install/rl_nav_harness/lib/rl_nav_harness/multihost --out runs/scale $(BENCH_ARGS)

REPEAT ?= 20
fuzz: setup
	$(ENV) ros_ws/install/rl_nav_harness/lib/rl_nav_harness/fuzz --out runs/fuzz --repeat $(REPEAT)

MINUTES ?= 60
soak: setup
	$(ENV) ros_ws/install/rl_nav_harness/lib/rl_nav_harness/soak --minutes $(MINUTES) --out runs/soak --progress

STUDY ?= quick
study: setup
	$(ENV) ros_ws/install/rl_nav_tools/lib/rl_nav_tools/study --preset $(STUDY) --out runs/study_$(STUDY)

CYCLES ?= 20
chaos: setup
	$(ENV) ros_ws/install/rl_nav_harness/lib/rl_nav_harness/chaos --cycles $(CYCLES) --out runs/chaos

clean:
	rm -rf ros_ws/build ros_ws/install ros_ws/log

distclean: clean
	rm -rf $(VENV)
