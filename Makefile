# Quick start: `make demo` and `make test` (see README.md). Everything else is optional.
BUILD ?= build
JOBS ?= $(shell nproc)
HMPS := $(BUILD)/app/hmps

.PHONY: setup build demo test test-asan fuzz verify verify-full bench format clean

setup:
	@bash scripts/setup.sh

$(BUILD)/CMakeCache.txt: | setup
	cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release

build: setup $(BUILD)/CMakeCache.txt
	cmake --build $(BUILD) -j $(JOBS)

demo: build
	$(HMPS) formfind cases/domains/cantilever_2x1x1_demo.json --out results/demo
	@echo "demo: results in results/demo (form.stl, summary.json, history.csv/svg, form.pvd for ParaView)"

# the tests build the MPI path too (HMPS_MPI: PETSc and Open MPI, installed by setup.sh --tests)
test: setup
	@bash scripts/setup.sh --tests
	cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release -DHMPS_MPI=ON
	cmake --build $(BUILD) -j $(JOBS)
	cd $(BUILD) && ctest --output-on-failure

# the sanitizer build (clang, AddressSanitizer + UndefinedBehaviorSanitizer, libFuzzer targets):
# slow to build on two cores (about 20 min) and to run, so it is not part of `make test`
ASAN_BUILD ?= build-asan
# OMP_WAIT_POLICY=passive: the test binaries do not re-exec with passive waits as hmps does, and
# spinning OpenMP barriers beside another job slow the sanitized suite several-fold
SAN_ENV := OMP_WAIT_POLICY=passive ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:strict_string_checks=1 \
	UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1:suppressions=$(CURDIR)/.ci/ubsan.supp \
	LSAN_OPTIONS=suppressions=$(CURDIR)/.ci/lsan.supp:print_suppressions=0
$(ASAN_BUILD)/CMakeCache.txt:
	bash scripts/setup.sh --sanitizers
	cmake -S . -B $(ASAN_BUILD) -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++ \
	  -DHMPS_NATIVE=OFF -DHMPS_FUZZ=ON

test-asan: $(ASAN_BUILD)/CMakeCache.txt
	cmake --build $(ASAN_BUILD) -j $(JOBS)
	cd $(ASAN_BUILD) && $(SAN_ENV) ctest --output-on-failure $(CTEST_ARGS)

# every fuzz target for FUZZ_SECONDS (default 600) from the committed seeds; findings in
# results/fuzz/<target>/ (crash-*, leak-*, timeout-*) and the grown corpus beside them
FUZZ_SECONDS ?= 600
FUZZ_TARGETS ?= case domain stl vtu checkpoint
fuzz: $(ASAN_BUILD)/CMakeCache.txt
	cmake --build $(ASAN_BUILD) -j $(JOBS) $(foreach t,$(FUZZ_TARGETS),--target fuzz_$(t))
	@for t in $(FUZZ_TARGETS); do \
	  mkdir -p results/fuzz/$$t/corpus; \
	  echo "fuzz: $$t for $(FUZZ_SECONDS) s"; \
	  (cd results/fuzz/$$t && $(SAN_ENV) $(CURDIR)/$(ASAN_BUILD)/fuzz/fuzz_$$t \
	    -max_total_time=$(FUZZ_SECONDS) -rss_limit_mb=4096 -timeout=60 -max_len=65536 \
	    -print_final_stats=1 corpus $(CURDIR)/fuzz/corpus/$$t) || exit 1; \
	done

verify: build
	$(HMPS) verify --out results/verify --json results/verify/verify.json

verify-full: build
	$(HMPS) verify --full --out results/verify-full --json results/verify-full/verify.json

bench: build
	$(HMPS) bench kernel --json results/bench/kernel.json
	$(HMPS) bench voxelize --repeats 3 --json results/bench/voxelize.json
	$(HMPS) bench static --out results/bench --json results/bench/static.json
	$(HMPS) bench multigrid --repeats 3 --out results/bench --json results/bench/multigrid.json
	$(HMPS) bench formfind --out results/bench/formfind --json results/bench/formfind.json
	$(HMPS) bench speed --out results/bench/speed --json results/bench/speed.json
	$(HMPS) bench quality --out results/bench/quality --json results/bench/quality.json

format:
	clang-format -i $$(git ls-files '*.cpp' '*.hpp')

clean:
	rm -rf $(BUILD)
