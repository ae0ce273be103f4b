# The two commands of the README, plus the benchmarks. Each creates .venv on first use
# and refreshes it when pyproject.toml changes.
VENV   ?= .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.i3sa-installed

.PHONY: demo test bench venv clean

demo: $(STAMP)
	$(VENV)/bin/i3sa run --robot sim-reemc --with-sim

test: $(STAMP)
	$(PY) -m pytest $(PYTEST_ARGS)

bench: $(STAMP)
	$(PY) -m benchmarks $(BENCH)

venv: $(STAMP)

# A sourced system ROS 2 (/opt/ros/jazzy) provides rclpy: use it and skip the ros-jazzy-* wheels.
$(STAMP): pyproject.toml
	@if python3 -c "import rclpy" 2>/dev/null; then \
	    echo "i3sa: using the system rclpy"; \
	    test -x $(PY) || python3 -m venv --system-site-packages $(VENV); \
	    $(PY) -m pip install -q --upgrade pip; \
	    $(PY) -m pip install -q -e ".[dev]"; \
	else \
	    test -x $(PY) || python3 -m venv $(VENV); \
	    $(PY) -m pip install -q --upgrade pip; \
	    $(PY) -m pip install -q -e ".[dev,ros]"; \
	fi
	@touch $(STAMP)

clean:
	rm -rf $(VENV)
