# The two commands of a fresh machine (README): `make demo` and `make test`.
# Both first run scripts/setup.sh (system packages, .venv, the project and its dev extras).
PY := .venv/bin/python
OUT ?= demo_out

.PHONY: setup demo test bench clean

setup:
	bash scripts/setup.sh

demo: setup
	$(PY) -m kitti_affordance.demo --out $(OUT)

test: setup
	$(PY) -m pytest -q tests

clean:
	rm -rf $(OUT) .pytest_cache
