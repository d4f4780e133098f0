# Quick start: `make demo` and `make test` (see README.md). Everything else is optional.
BUILD ?= build
JOBS ?= $(shell nproc)
HMPS := $(BUILD)/app/hmps

.PHONY: setup build demo test verify verify-full bench format clean

setup:
	@bash scripts/setup.sh

$(BUILD)/CMakeCache.txt: | setup
	cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release

build: setup $(BUILD)/CMakeCache.txt
	cmake --build $(BUILD) -j $(JOBS)

demo: build
	$(HMPS) formfind cases/domains/cantilever_2x1x1_demo.json --out results/demo
	@echo "demo: results in results/demo (form.stl, summary.json, history.csv/svg, form.pvd for ParaView)"

test: build
	cd $(BUILD) && ctest --output-on-failure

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
