# Thin wrapper: every target installs what is missing, builds with CMake, then runs.
PYTHON   := /usr/bin/python3
BUILD    := build
JOBS     ?= $(shell nproc)
CMAKE_FLAGS := -DCMAKE_BUILD_TYPE=Release -DPython_EXECUTABLE=$(PYTHON)

.PHONY: all deps build test test-cpp test-python demo bench clean

all: build

deps:
	@scripts/install-deps.sh

build: deps
	@cmake -S . -B $(BUILD) $(CMAKE_FLAGS) >/dev/null
	@cmake --build $(BUILD) -j $(JOBS)

test-cpp: build
	ctest --test-dir $(BUILD) --output-on-failure -j $(JOBS)

test-python: build
	PYTHONPATH=$(BUILD)/python $(PYTHON) -m pytest -q tests/python

test: test-cpp test-python

demo: build
	PYTHON=$(PYTHON) BUILD=$(BUILD) bash scripts/demo.sh

bench: build
	$(BUILD)/bin/plenillum bench

clean:
	rm -rf $(BUILD) out

# The Blender add-on for the current user (links it, records build/python, enables it).
.PHONY: blender-addon
blender-addon: build
	@scripts/install-blender-addon.sh $(abspath $(BUILD))/python
