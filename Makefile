# rclrc: `make reproduce` and `make test` work on a fresh Debian 12 machine (they install what is missing).
BUILD ?= build
JOBS ?= 2
# Extra CMake options, e.g. the native build: make test BUILD=build-native CMAKE_ARGS=-DRCLRC_NATIVE=ON
CMAKE_ARGS ?=
DEBIAN_PACKAGES = cmake make g++ pkg-config libeigen3-dev libyaml-cpp-dev liburdfdom-dev liburdfdom-headers-dev \
  libcli11-dev libgtest-dev libgmock-dev libbenchmark-dev pybind11-dev python3-dev python3-numpy \
  python3-matplotlib python3-yaml python3-pytest python3-pykdl liborocos-kdl-dev libmujoco-dev

.PHONY: all deps configure build test reproduce bench install clean format

all: build

deps:
	@missing=""; for p in $(DEBIAN_PACKAGES); do \
	  dpkg-query -W -f='$${Status}' $$p 2>/dev/null | grep -q "install ok installed" || missing="$$missing $$p"; \
	done; \
	if [ -n "$$missing" ]; then \
	  if [ "$$(id -u)" = "0" ]; then \
	    echo "Installing Debian packages:$$missing"; \
	    apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq $$missing; \
	  else \
	    echo "Missing Debian packages. Run:"; echo "  sudo apt-get install -y$$missing"; exit 1; \
	  fi; \
	fi

configure: deps
	cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release $(CMAKE_ARGS)

build: configure
	cmake --build $(BUILD) -j $(JOBS)

test: build
	cd $(BUILD) && ctest --output-on-failure -j $(JOBS)

reproduce: build
	$(BUILD)/apps/rclrc reproduce --out results
	@echo "Figures: results/fig2_trajectories.png results/fig3_comparison.png; numbers: results/summary.json"

bench: build
	$(BUILD)/bench/rclrc_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true

install: build
	cmake --install $(BUILD)

format:
	clang-format -i $$(git ls-files '*.cpp' '*.hpp')

clean:
	rm -rf $(BUILD)
