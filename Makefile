# Thin wrapper over the CMake presets: installs missing Debian packages, then
# configures, builds and runs. The build tree is build/.
.PHONY: all deps build demo test sanitize bench stability tradeoffs gait clean

DEMO_SCENE ?= scenes/seed-crawl.json
DEMO_OUT   ?= build/demo

all: build

deps:
	@scripts/install-deps.sh

build: deps
	cmake --preset default
	cmake --build --preset default

demo: build
	rm -rf $(DEMO_OUT)
	build/bin/lockworm run $(DEMO_SCENE) --out $(DEMO_OUT)

# The whole suite: the optimised build, then the unit tests again under
# AddressSanitizer and UndefinedBehaviorSanitizer.
test: build
	ctest --preset default
	$(MAKE) --no-print-directory sanitize

sanitize: deps
	cmake --preset sanitize
	cmake --build --preset sanitize
	ctest --preset sanitize

bench: build
	build/bin/lockworm-bench

# The whole stability matrix (tests/stability, labels stability-fast and
# stability-full; `make test` runs only the fast part): about 10 minutes.
stability: build
	ctest --preset stability

# The speed/accuracy study: rewrites docs/tradeoffs.csv, docs/tradeoffs.svg
# and the measured section of docs/tradeoffs.md (about 15 minutes).
tradeoffs: build
	build/bin/lockworm bench tradeoffs

# The gait adaptation sweep, water to agar on hls: rewrites docs/gait.csv
# and docs/gait.svg (about a minute; docs/locomotion.md).
gait: build
	build/bin/lockworm bench gait --csv docs/gait.csv --svg docs/gait.svg

clean:
	rm -rf build
