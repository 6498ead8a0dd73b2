# graspd: the two commands of the README.
#   make run   install what is missing, build (release), start graspd with embedded defaults
#   make test  the same set-up, then every test through ctest
JOBS ?= $(shell nproc)
PRESET ?= release

.PHONY: run test deps build bench load asan clean

deps:
	@scripts/install-deps

build: deps
	cmake --preset $(PRESET) >/dev/null
	cmake --build --preset $(PRESET) -j $(JOBS)

run: build
	@scripts/run

test: build
	ctest --preset $(PRESET) -j $(JOBS)

# Benchmarks with the measured table in bench/README.md.
bench: build
	build/$(PRESET)/bench/grasp_bench --benchmark_counters_tabular=true

# HTTP load on loopback with wrk (cache hits at 16 and 64 connections, cold plans).
load: build
	bench/load.sh

asan: deps
	$(MAKE) test PRESET=asan

clean:
	rm -rf build
