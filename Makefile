# Two commands do all the set-up on a fresh machine (Python >= 3.10 with venv):
#   make leaderboard   runs the main job
#   make test          runs the test suite
# Both create .venv on first use. TORCH pins the CPU wheel this project is tested with.
PYTHON ?= python3
VENV   ?= .venv
TORCH  ?= torch==2.13.0
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed

.PHONY: install test leaderboard leaderboard-full leaderboard-plants leaderboard-truck \
	leaderboard-identification lint bench clean

install: $(STAMP)

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet "$(TORCH)"
	$(PY) -m pip install --quiet -e ".[all,dev]"
	touch $(STAMP)

test: $(STAMP)
	$(VENV)/bin/ruff check .
	$(VENV)/bin/lint-imports --no-logo
	$(PY) -m pytest -q

# --resume: a rerun continues (or just re-renders) the sweep in results-quick.sqlite
leaderboard: $(STAMP)
	$(VENV)/bin/ocp-envs leaderboard --budget quick --resume

leaderboard-full: $(STAMP)
	$(VENV)/bin/ocp-envs leaderboard --budget full --resume --report-dir leaderboards

# the rig and robot envs (leaderboards/suites/), quick RL budget: about 30 minutes on 2 cores
PLANT_ENVS := HydraulicRigSine-v0 HydraulicRigSeismic-v0 ManutecR3MinEnergy-v0 \
	ManutecR3MinTime-v0 ManutecR3Obstacle-v0 ManutecR3Reach-v0
leaderboard-plants: $(STAMP)
	$(VENV)/bin/ocp-envs leaderboard --budget quick --resume --db results-plants-quick.sqlite \
		--report-dir leaderboards/plants-quick $(foreach e,$(PLANT_ENVS),--env ocp_envs/$(e))

# the truck's ride comfort (leaderboards/suites/truck.py), quick RL budget: minutes on 2 cores
# every estimator on every identification experiment (3 seeds, basins of 20 guesses)
leaderboard-identification: $(STAMP)
	$(VENV)/bin/ocp-envs identification-leaderboard --resume --out leaderboards/identification

leaderboard-truck: $(STAMP)
	$(VENV)/bin/ocp-envs leaderboard --budget quick --resume --workers 2 \
		--db results-truck-quick.sqlite --report-dir leaderboards/truck-quick \
		--env ocp_envs/TruckRideComfort-v0

lint: $(STAMP)
	$(VENV)/bin/ruff check .
	$(VENV)/bin/ruff format --check .

bench: $(STAMP)
	$(PY) benchmarks/make_bench.py $(if $(ONLY),--only $(ONLY))

clean:
	rm -rf $(VENV) *.egg-info .pytest_cache .ruff_cache
