# The two commands of the README, plus the benchmarks. Each creates .venv on first use
# and refreshes it when pyproject.toml changes.
VENV   ?= .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.i3sa-installed

.PHONY: demo test test-fast bench venv clean

demo: $(STAMP)
	$(VENV)/bin/i3sa run --robot sim-reemc --with-sim

# The suite runs on TEST_WORKERS pytest-xdist workers (one per core, at most 4), each on its own ROS domain;
# `make test-fast` leaves out what starts ROS processes or takes long (markers ros, slow).
TEST_WORKERS ?= $(shell n=$$(nproc 2>/dev/null || echo 2); [ "$$n" -gt 4 ] && n=4; echo $$n)
XDIST        := -n $(TEST_WORKERS) --dist loadgroup

test: $(STAMP)
	$(PY) -m pytest $(XDIST) $(PYTEST_ARGS)

test-fast: $(STAMP)
	$(PY) -m pytest $(XDIST) -m "not ros and not slow" $(PYTEST_ARGS)

bench: $(STAMP)
	$(PY) -m benchmarks $(BENCH)

# The checks that catch slips (config in pyproject.toml): pyflakes, bugbear and import order over the tree, and
# strict typing of analysis/, robot_config/, db/, conductor/results/ and i3sa_errors/. `make test` runs it first.
.PHONY: lint
lint: $(STAMP)
	$(VENV)/bin/ruff check .
	$(VENV)/bin/mypy

test: lint

venv: $(STAMP)

# A sourced system ROS 2 (/opt/ros/jazzy) provides rclpy: use it and skip the ros-jazzy-* wheels.
# uv installs the ~200 MB of wheels several times faster than pip; pip is the fallback.
$(STAMP): pyproject.toml
	@if python3 -c "import rclpy" 2>/dev/null; then \
	    echo "i3sa: using the system rclpy"; venvopt=--system-site-packages; extras=".[dev]"; \
	else \
	    venvopt=; extras=".[dev,ros]"; \
	fi; \
	test -x $(PY) || python3 -m venv --without-pip $$venvopt $(VENV) || exit 1; \
	echo "i3sa: installing into $(VENV) (first use takes a while)"; \
	if python3 -m pip install -q --target $(VENV)/.uv uv 2>/dev/null \
	    && $(VENV)/.uv/bin/uv pip install -q --python $(PY) pip -e "$$extras"; then :; \
	else $(PY) -m ensurepip -q && $(PY) -m pip install -q --upgrade pip && $(PY) -m pip install -q -e "$$extras" \
	    || exit 1; fi
	@touch $(STAMP)

clean:
	rm -rf $(VENV)
