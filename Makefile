# The README's two commands, and the few others a developer wants.
#   make demo   install what is missing, build the command line (release), solve the built-in
#               Cornell box and write out/cornell.exr, out/cornell.png and out/cornell.json
#   make test   install what is missing (clang for the sanitizer build, and the glTF validator the
#               tests run), then every test through CTest, each built once: the release build
#               (examples, command line, build checks, the benchmarks checked to compile) without
#               the unit tests, then the unit tests under ASan and UBSan (clang)
#   make bench  build and run the benchmarks (figures printed and saved, never asserted; quick)
#   make bench-full  the speed/accuracy study in full, into benchmarks/RESULTS.md
#   make bench-mitsuba  Mitsuba 3's pictures of the Cornell box and the room against hrad's reference
#   make fuzz   install clang, build the glTF loader's libFuzzer target in build/fuzz and fuzz it
#               for FUZZ_SECONDS (60); fails if it finds anything
# Everything is built under build/ by the CMake presets of CMakePresets.json.

JOBS ?= $(shell nproc)
PRESET ?= release
BUILD := build/$(PRESET)

.PHONY: all deps deps-test configure build demo test bench bench-deps bench-full bench-mitsuba fuzz clean

all: build

deps:
	@bash cmake/debian-deps.sh

deps-test:
	@bash cmake/debian-deps.sh --test

configure: deps
	cmake --preset $(PRESET) -DHRAD_BENCHMARKS_CHECK_ONLY=OFF

build: configure
	cmake --build --preset $(PRESET) -j $(JOBS)

# The demo needs the command line alone.
demo: configure
	cmake --build --preset $(PRESET) -j $(JOBS) --target hrad_cli
	@mkdir -p out
	$(BUILD)/examples/hrad solve cornell --render out/cornell.exr --render out/cornell.png \
	    --stats out/cornell.json

# Two builds, each test in one of them (but the fuzz replay, which checks something different in
# each: tests/CMakeLists.txt). First $(PRESET) without the unit tests (HRAD_BUILD_UNIT_TESTS=OFF;
# it stays so in build/$(PRESET) until configured with ON): the examples and the command line with
# their tests (the glTF export tests run the Khronos validator, which cmake/test-tools.sh installs
# with npm), the header, packaging and repository checks, the benchmarks checked to compile
# (HRAD_BENCHMARKS_CHECK_ONLY, -fsyntax-only; `make bench` builds them). Then the unit tests,
# built once, with AddressSanitizer and UndefinedBehaviorSanitizer (the asan preset: clang++-14,
# which compiles them in half the CPU time GCC 12 takes, 855 s against 1 675 s, and whose UBSan
# found a glTF export bug that GCC's did not; each test program one translation unit, 530 s in
# all; no examples, benchmarks or build checks; -O1) in build/asan.
test: deps-test
	cmake --preset $(PRESET) -DHRAD_BUILD_UNIT_TESTS=OFF -DHRAD_BENCHMARKS_CHECK_ONLY=ON
	cmake --build --preset $(PRESET) -j $(JOBS)
	@bash cmake/test-tools.sh build/tools
	ctest --preset $(PRESET) -j $(JOBS)
	cmake --preset asan
	cmake --build --preset asan -j $(JOBS)
	ctest --preset asan -j $(JOBS)

# Speed lives here, never in the tests: each benchmark prints its table and saves it under
# build/$(PRESET)/benchmarks/results/ (with the plots and RESULTS.md of the speed/accuracy study).
# bench-full runs the study in full and writes benchmarks/RESULTS.md and benchmarks/plots/, then
# bench_clusters in full, its plot into benchmarks/plots/clusters_scaling.png (the table, for
# benchmarks/CLUSTERS.md, beside the CSV).
RESULTS := $(BUILD)/benchmarks/results
PYTHON := /usr/bin/python3

bench-deps:
	@bash cmake/debian-deps.sh --bench

bench: bench-deps build
	@mkdir -p $(RESULTS)
	$(BUILD)/benchmarks/bench_visibility
	$(BUILD)/benchmarks/bench_hierarchical --quick
	$(BUILD)/benchmarks/bench_classic --quick
	$(BUILD)/benchmarks/bench_kernels --benchmark_min_time=0.2 \
	    --benchmark_out=$(RESULTS)/kernels.json --benchmark_out_format=json
	$(BUILD)/benchmarks/bench_tradeoff --quick
	$(BUILD)/benchmarks/bench_clusters --quick
	$(BUILD)/benchmarks/bench_link_budget --quick
	$(BUILD)/benchmarks/bench_dynamic --frames 3 --drift 10
	$(PYTHON) benchmarks/plot_tradeoff.py $(RESULTS) --command "make bench"
	$(PYTHON) benchmarks/plot_clusters.py $(RESULTS)/clusters_scaling.csv \
	    --markdown $(RESULTS)/clusters_scaling.md

bench-full: bench-deps build
	@mkdir -p $(RESULTS)
	$(BUILD)/benchmarks/bench_kernels --benchmark_min_time=0.5 \
	    --benchmark_out=$(RESULTS)/kernels.json --benchmark_out_format=json
	$(BUILD)/benchmarks/bench_tradeoff
	$(PYTHON) benchmarks/plot_tradeoff.py $(RESULTS) --plots benchmarks/plots \
	    --markdown benchmarks/RESULTS.md --command "make bench-full"
	$(BUILD)/benchmarks/bench_clusters
	$(BUILD)/benchmarks/bench_link_budget
	$(BUILD)/benchmarks/bench_dynamic
	cp $(RESULTS)/dynamic.md benchmarks/DYNAMIC.md
	$(PYTHON) benchmarks/plot_clusters.py $(RESULTS)/clusters_scaling.csv \
	    --plot benchmarks/plots/clusters_scaling.png --markdown $(RESULTS)/clusters_scaling.md

# A second, independent reference: the Cornell box and the furnished room rendered by Mitsuba 3
# (pinned, from PyPI, into build/tools by the script) against hrad::PathReference's pictures,
# bench_tradeoff's full references (computed once, then cached); the table in
# $(RESULTS)/mitsuba.md (benchmarks/MITSUBA.md has the runs).
MITSUBA_SPP ?= 1024
MITSUBA_RUNS ?= 16

bench-mitsuba: bench-deps build
	@mkdir -p $(RESULTS)
	$(BUILD)/benchmarks/bench_tradeoff --references-only --scenes cornell,furnished_room
	$(BUILD)/benchmarks/bench_mitsuba_scene $(RESULTS)/mitsuba 128 cornell furnished_room
	$(PYTHON) benchmarks/mitsuba_reference.py --scenes $(RESULTS)/mitsuba --references $(RESULTS) \
	    --mode full --spp $(MITSUBA_SPP) --runs $(MITSUBA_RUNS) --out $(RESULTS)/mitsuba.md \
	    cornell furnished_room

# The glTF loader under libFuzzer with ASan and UBSan (tests/fuzz), built by clang in its own
# build/fuzz. It starts from a copy of the stored inputs (the broken files of tests/data/bad, the
# good scenes of tests/data/gltf, the past findings) in build/fuzz/corpus, so tests/data is never
# written. A finding is saved as build/fuzz/artifacts/crash-*, leak-*, timeout-* or oom-*, and
# fails the target; tests/fuzz/README.md says how to make it a regression test.
FUZZ_SECONDS ?= 60
FUZZ_DIR := build/fuzz

fuzz:
	@bash cmake/debian-deps.sh --fuzz
	cmake -S . -B $(FUZZ_DIR) -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
	    -DCMAKE_CXX_COMPILER=clang++-14 -DHRAD_FUZZ=ON -DHRAD_BUILD_BENCHMARKS=OFF
	cmake --build $(FUZZ_DIR) -j $(JOBS) --target fuzz_gltf
	@mkdir -p $(FUZZ_DIR)/corpus $(FUZZ_DIR)/artifacts
	find tests/data/bad tests/data/gltf tests/fuzz/regressions -name '*.gl[tb]*' \
	    -exec cp {} $(FUZZ_DIR)/corpus/ \;
	$(FUZZ_DIR)/tests/fuzz/fuzz_gltf -max_total_time=$(FUZZ_SECONDS) -timeout=10 \
	    -rss_limit_mb=2048 -dict=tests/fuzz/gltf.dict -artifact_prefix=$(FUZZ_DIR)/artifacts/ \
	    -print_final_stats=1 $(FUZZ_DIR)/corpus

clean:
	rm -rf build
