# Thin wrapper over the CMake presets: installs missing Debian packages, then
# configures, builds and runs. The build tree is build/.
.PHONY: all deps build demo install soak test sanitize fuzz fuzz-build bench stability tradeoffs gait chemotaxis thermotaxis habituation clean

# The main job: the motor circuit of real neurons on the RTL engine, in closed
# loop with the body (about 7 s).
DEMO_SCENE ?= scenes/crawl-neural.json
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

# The program, the scenes and the docs under PREFIX (bin/, share/lockworm/,
# share/doc/lockworm/) and the Python package (lib/python3.11/dist-packages/
# lockworm, on Debian's path for PREFIX=/usr/local; python/README.md).
PREFIX ?= /usr/local
install: build
	cmake --install build --prefix $(PREFIX)

# The whole suite: the optimised build, then the unit tests again under
# AddressSanitizer and UndefinedBehaviorSanitizer, then each parser's fuzzer
# briefly (tests/fuzz).
test: build
	ctest --preset default
	$(MAKE) --no-print-directory sanitize
	$(MAKE) --no-print-directory fuzz FUZZ_SECONDS=20

# The parsers' libFuzzer targets (clang, ASan + UBSan), each run for
# FUZZ_SECONDS after replaying tests/fuzz/regressions; the corpora grow in
# build/fuzz/work across runs.
FUZZ_SECONDS ?= 300
CONNECTOME_DIR = $(shell sed -n 's/^LOCKWORM_CONNECTOME_DIR:PATH=//p' build/CMakeCache.txt 2>/dev/null)
fuzz-build: deps
	cmake --preset fuzz
	cmake --build --preset fuzz

fuzz: build fuzz-build
	tests/fuzz/run_fuzzers.sh build/fuzz/bin build/bin/lockworm $(FUZZ_SECONDS) build/fuzz/work "$(CONNECTOME_DIR)"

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

# One simulated hour of the full connectome on hls and ten minutes on rtl,
# watched for flat memory, flat cost and bounded energy (scripts/soak.sh;
# about 1.5 hours on one core).
SOAK_HLS_S ?= 3600
SOAK_RTL_S ?= 600
SOAK_EVERY ?= 60
soak: build
	scripts/soak.sh build/bin/lockworm $(SOAK_HLS_S) $(SOAK_RTL_S) build/soak $(SOAK_EVERY)

# The speed/accuracy study: rewrites docs/tradeoffs.csv, docs/tradeoffs.svg
# and the measured section of docs/tradeoffs.md (about 15 minutes).
tradeoffs: build
	build/bin/lockworm bench tradeoffs

# The gait adaptation sweep, water to agar on hls: rewrites docs/gait.csv
# and docs/gait.svg (about a minute; docs/locomotion.md).
gait: build
	build/bin/lockworm bench gait --csv docs/gait.csv --svg docs/gait.svg

# The chemotaxis plate assay on hls, 10 worms of 60 s, intact and with the
# attractant's sensing neurons ablated: rewrites docs/chemotaxis*.csv and
# .svg (about 80 s; docs/navigation.md).
chemotaxis: build
	build/bin/lockworm bench chemotaxis --csv docs/chemotaxis.csv --svg docs/chemotaxis.svg
	build/bin/lockworm bench chemotaxis --ablate ASEL,ASER --csv docs/chemotaxis-ablated.csv --svg docs/chemotaxis-ablated.svg

# Its thermotaxis twin on scenes/thermotaxis.json, intact and without AFD:
# docs/thermotaxis*.csv and .svg (about 75 s; docs/navigation.md).
thermotaxis: build
	build/bin/lockworm bench thermotaxis --csv docs/thermotaxis.csv --svg docs/thermotaxis.svg
	build/bin/lockworm bench thermotaxis --ablate AFD --csv docs/thermotaxis-ablated.csv --svg docs/thermotaxis-ablated.svg

# Tap habituation in behaviour on hls: trains of six 2 uN taps every 10 s
# and every 40 s, five worms each: rewrites docs/habituation.csv and .svg
# (about 80 s; docs/navigation.md).
habituation: build
	build/bin/lockworm bench habituation --csv docs/habituation.csv --svg docs/habituation.svg

clean:
	rm -rf build
