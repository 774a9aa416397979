# `make demo` and `make test` set everything up themselves: a fresh machine needs only python3.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed-stamp
export MPLBACKEND := Agg

.PHONY: demo test benchmark clean

$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[test]'
	touch $(STAMP)

# the main job on the default config: optimal step (from the committed warm start), then
# 10 steps semi-active and powered, the report in results/compare/
demo: $(STAMP)
	$(BIN)/biped-drake optimize --warm-start configs/warm_starts/paper_linear.yaml --out results
	$(BIN)/biped-drake compare --gait results/gait_simultaneous_linear.npz --steps 10 --out results/compare
	@echo "report: results/compare/report.md (and report.html, metrics.json, PNG figures)"

test: $(STAMP)
	$(BIN)/python -m pytest -q

benchmark: $(STAMP)
	$(BIN)/python benchmarks/simulate.py
	$(BIN)/python benchmarks/optimize.py

clean:
	rm -rf $(VENV) results .pytest_cache
