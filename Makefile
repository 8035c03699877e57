# Thin wrapper: every target installs what is missing, builds with CMake, then runs.
PYTHON   := /usr/bin/python3
BUILD    := build
JOBS     ?= $(shell nproc)
CMAKE_FLAGS := -DCMAKE_BUILD_TYPE=Release -DPython_EXECUTABLE=$(PYTHON)
# ccache (used when installed) keys on paths relative to the checkout, so a fresh clone in
# another folder (CI) reuses objects compiled in this one.
export CCACHE_BASEDIR := $(CURDIR)

.PHONY: all deps build test test-cpp test-python test-sanitize test-fuzz demo bench clean

all: build

deps:
	@scripts/install-deps.sh

build: deps
	@cmake -S . -B $(BUILD) $(CMAKE_FLAGS) >/dev/null
	@cmake --build $(BUILD) -j $(JOBS)

test-cpp: build
	ctest --test-dir $(BUILD) --output-on-failure -j $(JOBS)

# One pytest worker per core (python3-pytest-xdist); a file's tests stay on one worker, so a
# module's fixtures (a capture, a Slurm cluster, a browser) are made once.
test-python: build
	PYTHONPATH=$(BUILD)/python $(PYTHON) -m pytest -q -n $(JOBS) --dist loadfile tests/python

# The C++ tests again under AddressSanitizer + UndefinedBehaviorSanitizer, in their own build dir
# (only the test binaries are built there). ASAN_SKIP names tests (a ctest -E regex) that exercise
# no code the others do not, but whose numerical loops take minutes when instrumented: they run
# in the normal build only.
ASAN_BUILD := build-asan
# -O1 with line tables only (-g1): ASan's reports keep file:line, and its build, the longest of
# make test's three, compiles 35-40 % faster than at -O2 -g (measured per file).
ASAN_OPT   := -O1 -g1 -DNDEBUG
ASAN_SKIP  ?= ShBasis.OrthonormalToLmax64OnEveryExactGrid|Projection.HighOrderQuadratureRoundTrip
test-sanitize: deps
	@cmake -S . -B $(ASAN_BUILD) -DCMAKE_BUILD_TYPE=RelWithDebInfo -DPLENILLUM_SANITIZE=ON \
	  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="$(ASAN_OPT)" -DPython_EXECUTABLE=$(PYTHON) >/dev/null
	@cmake --build $(ASAN_BUILD) -j $(JOBS) --target plenillum_tests plenillum_oiio_tests
	ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1 \
	  ctest --test-dir $(ASAN_BUILD) --output-on-failure -j $(JOBS) -E '$(ASAN_SKIP)'

# libFuzzer targets (tests/fuzz, clang) for the .pif reader and the manifest parser, each run
# FUZZ_SECONDS from the committed seed corpus; any crash fails the target.
FUZZ_BUILD   := build-fuzz
FUZZ_SECONDS ?= 20
test-fuzz: deps
	@cmake -S . -B $(FUZZ_BUILD) -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++ \
	  -DPLENILLUM_FUZZ=ON -DPython_EXECUTABLE=$(PYTHON) >/dev/null
	@cmake --build $(FUZZ_BUILD) -j $(JOBS) --target plenillum_fuzzers
	@scripts/run-fuzzers.sh $(FUZZ_BUILD) $(FUZZ_SECONDS)

test: test-cpp test-python test-sanitize test-fuzz

demo: build
	PYTHON=$(PYTHON) BUILD=$(BUILD) bash scripts/demo.sh

bench: build
	$(BUILD)/bin/plenillum bench

clean:
	rm -rf $(BUILD) $(ASAN_BUILD) $(FUZZ_BUILD) out

# The Blender add-on for the current user (links it, records build/python, enables it).
.PHONY: blender-addon
blender-addon: build
	@scripts/install-blender-addon.sh $(abspath $(BUILD))/python

# The add-on as a zip for Blender's Preferences > Add-ons > Install, with the compiled core
# bundled (docs/install.md).
.PHONY: blender-addon-zip
blender-addon-zip: build
	@$(PYTHON) scripts/make-blender-addon-zip.py $(BUILD)/python $(BUILD)/plenillum_blender.zip
