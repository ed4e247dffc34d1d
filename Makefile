# Set-up and everyday commands. `make demo` and `make test` each install everything they need.
VENV ?= .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed
OUT ?= out

.PHONY: install system-deps demo test quick sweep lint unit bench clean

# Debian packages: real furniture models and check_urdf. Best effort: skipped without root/apt;
# the project falls back to primitive furniture and skips the check_urdf test.
system-deps:
	@if [ "$$(id -u)" = "0" ] && command -v apt-get >/dev/null; then \
	  if ! dpkg -s sweethome3d-furniture liburdfdom-tools >/dev/null 2>&1; then \
	    apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq sweethome3d-furniture liburdfdom-tools >/dev/null; \
	  fi; \
	else echo "system-deps: not root or no apt-get; skipping Debian packages (see README)"; fi

# torch through pip, which takes the machine's CPU build; uv then installs the rest several times faster
# than pip (it leaves the installed torch, which satisfies the constraint). uv reads only PyPI: where it
# cannot install, pip (with the machine's own indexes) does, at the same versions. The ROS 2 door (the
# ros2 extra and the interface packages built from ros2_interfaces/, whose cmake build runs while uv
# installs the other extras) is best effort: without it all but `--transport ros2` / `--robot ros2`
# works, and its tests are skipped with the reason.
UV = $(VENV)/bin/uv pip install -q --python $(PY) -c constraints.txt
$(STAMP): pyproject.toml constraints.txt $(wildcard ros2_interfaces/* ros2_interfaces/*/* ros2_interfaces/*/msg/*)
	python3 -m venv $(VENV)
	$(PY) -m pip install -q -c constraints.txt torch==2.13.0
	$(PY) -m pip install -q -c constraints.txt uv || true
	@mkdir -p build; ros2=0; \
	if $(UV) -e '.[ros2]' -r ros2_interfaces/build-requirements.txt; then \
	  SKIP_PIP=1 bash ros2_interfaces/build.sh $(VENV) build/ros2_interfaces > build/ros2_interfaces.log 2>&1 & ros2=$$!; \
	fi; \
	$(UV) -e '.[all]' || $(PY) -m pip install -q -c constraints.txt -e '.[all]' || { [ $$ros2 = 0 ] || wait $$ros2; exit 1; }; \
	if [ $$ros2 = 0 ] || ! wait $$ros2; then \
	  cat build/ros2_interfaces.log 2>/dev/null; echo "make install: the ROS 2 door is not installed (see above); everything else is"; \
	fi
	touch $@

install: system-deps $(STAMP)

demo: install
	$(VENV)/bin/finder demo --out $(OUT)/demo

lint: $(STAMP)
	$(VENV)/bin/ruff check .
	$(VENV)/bin/mypy

unit: $(STAMP)
	$(PY) -m pytest -q -n auto

# The fast tests, under a minute over two cores: everything but the tests marked slow or sim (a serial
# run, `pytest -m "not slow and not sim"`, counts what it left out at the end).
quick: $(STAMP)
	$(PY) -m pytest -q -n auto -m "not slow and not sim"
	@echo "left out: the tests marked slow or sim; make test runs them all"

# The sweeps that make test only samples: a few thousand generated houses saved and loaded.
sweep: $(STAMP)
	$(PY) -m pytest -q -n auto --sweep -m sweep

# Every test, over all cores (a file's tests on one worker, so module fixtures are built once), with mypy
# checking alongside; its report is shown if it fails, so that pytest's summary stays the last line.
test: install
	$(VENV)/bin/ruff check .
	@$(VENV)/bin/mypy > $(VENV)/mypy.log 2>&1 & mypy=$$!; \
	$(PY) -m pytest -q -n auto --dist loadfile; tests=$$?; \
	if ! wait $$mypy; then cat $(VENV)/mypy.log; exit 1; fi; exit $$tests

bench: install
	for b in benchmarks/bench_*.py; do echo "== $$b"; $(PY) $$b || exit 1; done

clean:
	rm -rf $(VENV) $(OUT) build *.egg-info .mypy_cache .ruff_cache .pytest_cache
