# The README's two commands, and the few others a developer wants.
#   make demo   install what is missing, build (release), solve the built-in Cornell box
#   make test   install what is missing, build, run every test through CTest
# Everything is built under build/ by the CMake presets of CMakePresets.json.

JOBS ?= $(shell nproc)
PRESET ?= release
BUILD := build/$(PRESET)

.PHONY: all deps configure build demo test clean

all: build

deps:
	@bash cmake/debian-deps.sh

configure: deps
	cmake --preset $(PRESET)

build: configure
	cmake --build --preset $(PRESET) -j $(JOBS)

demo: build
	@mkdir -p out
	$(BUILD)/examples/01_scene_info cornell --json out/cornell_scene.json

test: build
	ctest --preset $(PRESET) -j $(JOBS)

clean:
	rm -rf build
