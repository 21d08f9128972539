# youbot: one entry point for set-up, build, run, test and benchmarks.
#   make run    install what is missing, build, start the server and run the demo mission
#   make test   install what is missing, build and run every test
#   make bench  build and print the benchmark tables

# The one list of Debian packages the project needs.
DEB_PACKAGES := \
  build-essential cmake pkg-config git bzip2 \
  libgrpc++-dev protobuf-compiler-grpc libprotobuf-dev protobuf-compiler grpc-proto \
  libmujoco-dev libeigen3-dev libopencv-imgproc-dev libopencv-imgcodecs-dev \
  nlohmann-json3-dev libboost-dev libssl-dev libgtest-dev libgmock-dev \
  clang libclang-rt-14-dev \
  python3 python3-grpcio python3-grpc-tools python3-numpy python3-tqdm \
  chromium
# Node.js and npm come from Debian only where the machine has no node yet.
NODE_PACKAGES := nodejs npm

BUILD_DIR ?= build
JOBS ?= $(shell nproc)
GRPC_PORT ?= 50051
HTTP_PORT ?= 8080
PY := /usr/bin/python3
export PLAYWRIGHT_CHROMIUM := /usr/bin/chromium

.PHONY: deps deps-apt deps-npm build test bench run clean

deps: deps-apt deps-npm

deps-apt:
	@missing=$$(for p in $(DEB_PACKAGES); do \
	    dpkg-query -W -f='$${Status}\n' $$p 2>/dev/null | grep -q 'install ok installed' || echo $$p; done); \
	if [ -n "$$missing" ]; then \
	  echo "installing Debian packages:" $$missing; \
	  apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends $$missing; \
	else echo "Debian packages: all present"; fi
	@command -v npm >/dev/null 2>&1 || { apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends $(NODE_PACKAGES); }

deps-npm:
	@for d in web clients/node; do \
	  if [ -f $$d/package.json ] && [ ! -d $$d/node_modules ]; then \
	    echo "npm install in $$d"; (cd $$d && npm ci --no-audit --no-fund --loglevel=error) || exit 1; \
	  fi; done

build: deps
	cmake -S . -B $(BUILD_DIR) -DCMAKE_BUILD_TYPE=Release
	cmake --build $(BUILD_DIR) -j $(JOBS)

test: build
	cd $(BUILD_DIR) && ctest --output-on-failure --timeout 1200 -j $(JOBS)

bench: build
	$(BUILD_DIR)/tests/bench/youbot_bench

run: build
	@GRPC_PORT=$(GRPC_PORT) HTTP_PORT=$(HTTP_PORT) BUILD_DIR=$(BUILD_DIR) ./server/run_demo.sh

clean:
	rm -rf $(BUILD_DIR)
