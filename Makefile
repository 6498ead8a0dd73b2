# graspd: the two commands of the README.
#   make run   install what is missing, build (release), start graspd with embedded defaults
#   make test  the same set-up, then every test through ctest, then a short fuzzing run
# docs/testing.md: make fuzz-smoke, make fuzz, make asan, make tsan, make sanitize.
JOBS ?= $(shell nproc)
PRESET ?= release
FUZZ_SMOKE_SECONDS ?= 10
FUZZ_SECONDS ?= 600

.PHONY: run test suite deps build bench load tidy fuzz-build fuzz-smoke fuzz asan tsan sanitize clean

deps:
	@scripts/install-deps

build: deps
	cmake --preset $(PRESET) >/dev/null
	cmake --build --preset $(PRESET) -j $(JOBS)

run: build
	@scripts/run

# The ctest suite of one preset.
suite: build
	ctest --preset $(PRESET) -j $(JOBS)

test: suite
	$(MAKE) fuzz-smoke

# clang-tidy with the project's checks (.clang-tidy) over every source of the libraries, the
# programs, the benches and the shared test support; any finding fails. Needs only the configured
# compile database, not a build.
TIDY_SOURCES = '$(CURDIR)/(core|api|vision|render|server|client|bench|tests/support)/.*\.cpp$$'
tidy: deps
	cmake --preset $(PRESET) >/dev/null
	run-clang-tidy -quiet -p build/$(PRESET) -j $(JOBS) $(TIDY_SOURCES) >build/$(PRESET)/tidy.log 2>&1; \
	  status=$$?; grep -E '(warning|error):' build/$(PRESET)/tidy.log | sort -u; \
	  if [ $$status -eq 0 ]; then echo "tidy: clean"; else echo "tidy: findings (build/$(PRESET)/tidy.log)"; fi; \
	  exit $$status

# Benchmarks with the measured table in bench/README.md.
bench: build
	build/$(PRESET)/bench/grasp_bench --benchmark_counters_tabular=true

# HTTP load on loopback with wrk (cache hits at 16 and 64 connections, cold plans).
load: build
	bench/load.sh

# libFuzzer targets (tests/fuzz, clang, ASan + UBSan) in build/fuzz; the committed corpora are
# replayed once, then each target runs FUZZ_SMOKE_SECONDS (fuzz-smoke) or FUZZ_SECONDS (fuzz).
fuzz-build: deps
	cmake --preset fuzz >/dev/null
	cmake --build --preset fuzz -j $(JOBS)
	ctest --preset fuzz -j $(JOBS)

fuzz-smoke: fuzz-build
	tests/fuzz/run.sh build/fuzz $(FUZZ_SMOKE_SECONDS)

fuzz: fuzz-build
	tests/fuzz/run.sh build/fuzz $(FUZZ_SECONDS)

# Sanitizers: every report is fatal (-fno-sanitize-recover=all, halt_on_error) and written to
# build/<preset>/sanitizer-logs/, which must stay empty: a report from a graspd child process
# whose exit status a test ignores still fails the run.
SAN_LOGS = $(CURDIR)/build/$(1)/sanitizer-logs
# After ctest (whatever its status): print every report and fail if there is one.
SAN_CHECK = if ls $(call SAN_LOGS,$(1))/* >/dev/null 2>&1; then \
	  echo "sanitizer reports in build/$(1)/sanitizer-logs:"; cat $(call SAN_LOGS,$(1))/*; status=1; \
	else echo "$(1): no sanitizer reports"; fi; exit $$status

# The whole ctest suite under ASan + UBSan (leak checks on), but the tests labelled slow: the
# tray oracle's 60 000 scored poses per tray are plain arithmetic the release suite already
# runs, and under ASan they took 324 of the suite's 555 s (2-core VM).
asan: deps
	cmake --preset asan >/dev/null
	cmake --build --preset asan -j $(JOBS)
	rm -rf $(call SAN_LOGS,asan) && mkdir -p $(call SAN_LOGS,asan)
	ASAN_OPTIONS=halt_on_error=1:detect_leaks=1:log_path=$(call SAN_LOGS,asan)/asan \
	UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1:log_path=$(call SAN_LOGS,asan)/ubsan \
	ctest --preset asan -j $(JOBS) -LE slow; status=$$?; $(call SAN_CHECK,asan)

# The server, cache and pool tests under TSan: grasp_server_test (result cache, worker pool,
# config, the lock-free stderr logger, the connection watchdog, the metrics),
# grasp_client_http_test (the TSan graspd over HTTP) and grasp_similar_cache_test (a similar
# hit's verification, whose jobs the workers share).
TSAN_TARGETS = grasp_server_test grasp_client_http_test grasp_similar_cache_test graspd
TSAN_TESTS = ^(ResultCache|WorkerPool|Admission|Config|PlanAnswer|EventLog|StderrLogger|Watchdog|Metrics|BoundedTaskQueue|IdleConnections|SocketStream|ClientTest|ClientRetry|ClientAuth|SimilarCache)\.
tsan: deps
	cmake --preset tsan >/dev/null
	cmake --build --preset tsan -j $(JOBS) --target $(TSAN_TARGETS)
	rm -rf $(call SAN_LOGS,tsan) && mkdir -p $(call SAN_LOGS,tsan)
	TSAN_OPTIONS=halt_on_error=1:second_deadlock_stack=1:suppressions=$(CURDIR)/tests/tsan.supp:log_path=$(call SAN_LOGS,tsan)/tsan \
	ctest --preset tsan -j $(JOBS) -R '$(TSAN_TESTS)'; status=$$?; $(call SAN_CHECK,tsan)

sanitize: asan tsan

clean:
	rm -rf build
