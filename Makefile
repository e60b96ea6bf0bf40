# Quick start: `make demo`, `make test`. The virtual environment lives in .venv and is created when missing.
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed

.PHONY: demo test test-slow lint check-wheel check-viewer install system-deps viewer-deps clean

$(PY):
	$(PYTHON) -m venv $(VENV)

# Reinstall when the project's metadata changes.
$(STAMP): pyproject.toml | $(PY)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e '.[test,lint]'
	touch $(STAMP)

install: $(STAMP)

# Chromium, for the check in a real browser (the slow test and check-viewer); Debian's package;
# and the check's Python side, the extra [viewer-check] (websockets, Pillow).
viewer-deps: $(STAMP)
	$(PY) -m pip install --quiet -e '.[viewer-check]'
	@if ! command -v chromium >/dev/null; then \
		if [ "$$(id -u)" = 0 ] && command -v apt-get >/dev/null; then \
			apt-get update -qq && apt-get install -y -qq --no-install-recommends chromium; \
		else \
			echo "the browser check needs Chromium: sudo apt-get install chromium" >&2; \
		fi; \
	fi

# The demo: a simulated operator picks and places the box by gestures (out/demo.rrd, out/summary.json).
demo: system-deps $(STAMP)
	$(VENV)/bin/glove-teleop demo --out out/

# Debian packages the tests and pictures need: OSMesa, MuJoCo's CPU renderer on a machine without a
# display. Installed when missing and we may (root); otherwise say what to install.
system-deps:
	@if ! ldconfig -p 2>/dev/null | grep -q libOSMesa; then \
		if [ "$$(id -u)" = 0 ] && command -v apt-get >/dev/null; then \
			apt-get update -qq && apt-get install -y -qq --no-install-recommends libosmesa6; \
		else \
			echo "offscreen rendering needs OSMesa: sudo apt-get install libosmesa6" >&2; \
		fi; \
	fi

test: system-deps $(STAMP)
	$(PY) -m pytest -q

# The slow checks also run the optional backends: Ray (extra [cluster]) and MP4 video ([video]).
test-slow: system-deps viewer-deps $(STAMP)
	$(PY) -m pip install --quiet -e '.[test,lint,cluster,video,viewer-check]'
	$(PY) -m pytest -q -m slow

# Static checks: lint, formatting and types (all three clean is part of CI).
lint: $(STAMP)
	$(VENV)/bin/ruff check .
	$(VENV)/bin/ruff format --check .
	$(VENV)/bin/mypy

# The demo's recording in a real browser: served by `rerun --web-viewer` on loopback, screenshotted
# in headless Chromium (software GL), judged (the cell in the 3D view, plots beside it), then
# watched until the whole session shows: the frames settle with the time cursor at the end.
check-viewer: viewer-deps demo
	$(PY) scripts/check_viewer.py out/demo.rrd --out out/viewer.png

# The installed package stands alone: build a wheel, install it into a fresh venv in a temporary
# folder (never inside the tree), and run commands that need the shipped MJCF models and data there.
check-wheel: $(STAMP)
	@set -e; d=$$(mktemp -d); trap 'rm -rf "$$d"' EXIT; \
	$(PY) -m pip wheel --quiet --no-deps --wheel-dir "$$d" .; \
	$(PYTHON) -m venv "$$d/venv"; \
	"$$d/venv/bin/pip" install --quiet "$$d"/*.whl; \
	cd "$$d"; \
	./venv/bin/glove-teleop --version; \
	./venv/bin/glove-teleop demo --help > /dev/null; \
	./venv/bin/glove-teleop jog --commands "X+ 1; STOP 0.5"; \
	./venv/bin/glove-teleop simulate --stats > stats.txt; tail -n 1 stats.txt

clean:
	rm -rf $(VENV) .pytest_cache .hypothesis build
