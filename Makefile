# graspil_ros: every set-up step on a fresh machine. `make demo` and `make test` first run
# `make setup`; a second `make setup` finds every stamp fresh and does nothing.
PYTHON ?= python3.11
VENV   ?= .venv
PY     := $(VENV)/bin/python
PIP    := $(PY) -m pip --disable-pip-version-check -q
CONSTRAINTS := -c requirements/constraints.txt
DEMO_OUT ?= demo_out
PYTEST_ARGS ?=

PKG_SOURCES := $(shell find graspil_ros config launch resource -type f -not -name '*.pyc' -not -path '*/__pycache__/*' 2>/dev/null) setup.py setup.cfg package.xml
IFACE_SOURCES := $(shell find msg_defs -type f 2>/dev/null)

.PHONY: setup test lint demo bench-deps clean distclean
.DEFAULT_GOAL := setup

setup: $(VENV)/.stamp-package $(VENV)/.stamp-xvfb

$(VENV)/.stamp-venv:
	@tools/check_prereqs.sh $(PYTHON)
	$(PYTHON) -m venv $(VENV)
	$(PIP) install --upgrade "pip==24.3.1" "setuptools==75.6.0" "wheel==0.45.1"
	@touch $@

$(VENV)/.stamp-requirements: $(VENV)/.stamp-venv requirements/ros.txt requirements/runtime.txt requirements/test.txt requirements/constraints.txt tools/ament_prefix.pth
	@echo "setup: installing pinned requirements into $(VENV)"
	$(PIP) install $(CONSTRAINTS) -r requirements/ros.txt -r requirements/runtime.txt -r requirements/test.txt
	@# AMENT_PREFIX_PATH: the wheels use the venv as ROS prefix but do not say so.
	cp tools/ament_prefix.pth "$$($(PY) -c 'import sysconfig; print(sysconfig.get_paths()["purelib"])')/graspil_ament_prefix.pth"
	@touch $@

$(VENV)/.stamp-interfaces: $(VENV)/.stamp-requirements $(IFACE_SOURCES) tools/build_interfaces.sh
	tools/build_interfaces.sh $(VENV) build/graspil_interfaces
	@touch $@

$(VENV)/.stamp-package: $(VENV)/.stamp-interfaces $(PKG_SOURCES) tools/compile_numba.sh
	@echo "setup: installing graspil_ros into $(VENV)"
	@# numba's cache index checks only the file of each compiled function, not the files of
	@# the compiled functions it calls: a cache kept across a source change can run the old
	@# callee (measured: stale kernels made torque reproductions diverge). Start empty.
	find graspil_ros $(VENV)/lib/python*/site-packages/graspil_ros \( -name '*.nbi' -o -name '*.nbc' \) -delete 2>/dev/null || true
	$(PIP) install --no-deps --no-build-isolation --force-reinstall .
	@rm -rf build/lib build/bdist* graspil_ros.egg-info
	@# compile the simulator's, the learning core's and the controller's numba code into
	@# their caches, for the installed copy (nodes, the demo) and for this checkout (tests
	@# import it from here), the two copies at once
	tools/compile_numba.sh $(PY)
	@touch $@

$(VENV)/.stamp-xvfb: $(VENV)/.stamp-venv tools/install_xvfb.sh
	@tools/install_xvfb.sh
	@touch $@

lint: setup
	$(VENV)/bin/ruff check .

test: setup
	$(VENV)/bin/ruff check .
	@# pytest's exit 5 ("no tests collected", e.g. a -k filter that matches nothing in a
	@# partial run) is not a failure; every other non-zero exit is.
	@$(PY) -m pytest $(PYTEST_ARGS); rc=$$?; \
	  if [ $$rc -eq 5 ]; then echo "make test: no tests collected; not a failure"; exit 0; fi; \
	  exit $$rc

demo: setup
	$(VENV)/bin/graspil demo --out $(DEMO_OUT)

bench-deps: setup
	$(PIP) install $(CONSTRAINTS) -r requirements/bench.txt

clean:
	rm -rf build *.egg-info .pytest_cache .ruff_cache $(DEMO_OUT)

distclean: clean
	rm -rf $(VENV)
