# Set-up and entry points. Every target creates the virtual environment first if needed.
PYTHON ?= python3
VENV ?= .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.prosgrasp-installed
# Where pip finds the CPU build of torch. These machines keep its wheel on disk (pip's
# find-links), so nothing is needed; elsewhere PyPI's torch is a CUDA build, so pass
#   make test TORCH_PIP_ARGS="--index-url https://download.pytorch.org/whl/cpu"
TORCH_PIP_ARGS ?=

.PHONY: setup demo demo-gentle grasp-demo benchmark test docs clean

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install -q --upgrade pip
	# The CPU build of torch first: a bare "torch" requirement would pull a CUDA build.
	$(PY) -m pip install -q $(TORCH_PIP_ARGS) torch==2.13.0
	$(PY) -m pip install -q -e ".[test,ray]"
	touch $(STAMP)

setup: $(STAMP)

# The main job: train the default PPO policy, then benchmark it (about 6 minutes here; 9 with the set-up)
# against the papers' rule-based controller on 200 held-out scenarios.
demo: $(STAMP)
	MUJOCO_GL=egl $(PY) -m train.default_job --out runs/default

# The same for the shipped gentle policy (PPO on top of the load-ratio rule; lighter grip, fewer cups kept).
demo-gentle: $(STAMP)
	MUJOCO_GL=egl $(PY) -m train.default_job --job gentle --out runs/gentle

# The shipped default policy against the rule-based controller, without training.
benchmark: $(STAMP)
	MUJOCO_GL=egl $(PY) -m train.default_job --policy agents/pretrained/ppo_default --out runs/benchmark_pretrained

# One knocked grasp: summary and force-trace plot in runs/demo/.
grasp-demo: $(STAMP)
	MUJOCO_GL=egl $(PY) -m envs.demo --out runs/demo

# One test file per worker, a worker per core (a file's fixtures are made once); the slowest
# tests are listed at the end.
test: $(STAMP)
	MUJOCO_GL=egl $(PY) -m pytest -q -n auto --dist loadfile --durations=15

# The documentation site in site/: docs/ and the API reference from the docstrings (mkdocs.yml).
docs: $(STAMP)
	$(PY) -m mkdocs build --strict --site-dir site

clean:
	rm -rf $(VENV) runs site .pytest_cache
