# `make demo` and `make test` set everything up themselves: a fresh machine needs only python3.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed-stamp
export MPLBACKEND := Agg

.PHONY: demo test lint format lock benchmark clean browser

# the exact versions of requirements.lock, then the package itself (its ranges already met)
$(STAMP): pyproject.toml requirements.lock
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -r requirements.lock
	$(BIN)/python -m pip install --quiet --no-deps -e .
	touch $(STAMP)

# the main job on the default config: the optimal step from the default guess at the paper's
# timing (SSP/DSP1/DSP2 0.5 s each), then 10 steps semi-active and powered, the report in
# results/compare/; the 3D gait of that step, its frontal plane designed from the committed
# start (results/gait3d.npz), and its 10 steps in 3D, the
# report in results/compare3d/; each walk's Meshcat replay beside its report (--html)
demo: $(STAMP)
	$(BIN)/biped-drake optimize --out results
	$(BIN)/biped-drake compare --gait results/gait_simultaneous_linear.npz --steps 10 --out results/compare --html
	$(BIN)/biped-drake frontal --gait results/gait_simultaneous_linear.npz --warm-start configs/warm_starts/frontal_paper.yaml --out results
	$(BIN)/biped-drake compare --dim 3d --gait results/gait_simultaneous_linear.npz --gait3d results/gait3d.npz \
		--steps 10 --out results/compare3d --html
	@echo "reports: results/compare/report.md (sagittal), results/compare3d/report.md (3D); report.html, metrics.json, PNG figures"
	@echo "replays: replay_semi_active.html, replay_powered.html in each (open report.html or either page in a browser)"

# on every core (pytest-xdist); each test file on one worker, so a module's fixtures are built once
test: $(STAMP) lint browser
	$(BIN)/python -m pytest -q -n auto --dist loadfile

# the browser of tests/test_browser.py: Debian's chromium and chromium-driver, installed with apt
# when missing and apt is usable (root); never fails the build (the test then skips, or fails
# under CI=true, saying why)
browser:
	@if [ -x /usr/bin/chromium ] && [ -x /usr/bin/chromedriver ]; then :; \
	elif command -v apt-get >/dev/null && [ "$$(id -u)" = 0 ]; then \
		echo "installing chromium and chromium-driver (apt-get) for tests/test_browser.py"; \
		{ apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends \
			chromium chromium-driver; } >/dev/null 2>&1 \
			|| echo "warning: apt-get could not install chromium; tests/test_browser.py will skip"; \
	else echo "warning: no /usr/bin/chromium and no apt-get as root; tests/test_browser.py will skip"; fi

# ruff: lint and format, checked (`make format` applies the format)
lint: $(STAMP)
	$(BIN)/ruff check biped_drake tests benchmarks
	$(BIN)/ruff format --check biped_drake tests benchmarks

format: $(STAMP)
	$(BIN)/ruff format biped_drake tests benchmarks

# requirements.lock from pyproject.toml's ranges, held to the versions installed now (pip-tools)
lock: $(STAMP)
	$(BIN)/python -m pip install --quiet pip-tools
	$(BIN)/pip freeze --exclude-editable > $(VENV)/freeze.txt
	$(BIN)/pip-compile --quiet --extra test --strip-extras -c $(VENV)/freeze.txt --no-emit-index-url \
		--no-emit-find-links --no-annotate --no-header --output-file requirements.lock pyproject.toml

benchmark: $(STAMP)
	$(BIN)/python benchmarks/simulate.py
	$(BIN)/python benchmarks/optimize.py

clean:
	rm -rf $(VENV) results .pytest_cache .ruff_cache
