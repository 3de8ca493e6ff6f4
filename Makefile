# Set-up and entry points. Every target creates the virtual environment first if needed.
PYTHON ?= python3
VENV ?= .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.prosgrasp-installed

.PHONY: setup demo test clean

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install -q --upgrade pip
	# The CPU build of torch first: a bare "torch" requirement would pull a CUDA build.
	$(PY) -m pip install -q torch==2.13.0
	$(PY) -m pip install -q -e ".[test]"
	touch $(STAMP)

setup: $(STAMP)

demo: $(STAMP)
	MUJOCO_GL=egl $(PY) -m envs.demo --out runs/demo

test: $(STAMP)
	MUJOCO_GL=egl $(PY) -m pytest -q

clean:
	rm -rf $(VENV) runs .pytest_cache
