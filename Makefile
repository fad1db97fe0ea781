# omnindt entry points. Each target installs missing Debian packages first (Tools/setup.sh is
# idempotent and takes well under a second when nothing is missing).
BUILD_DIR ?= build
TSAN_DIR ?= build-tsan
ASAN_DIR ?= build-asan
FUZZ_DIR ?= build-fuzz
JOBS ?= $(shell nproc 2>/dev/null || echo 2)
CMAKE_FLAGS ?= -DCMAKE_BUILD_TYPE=RelWithDebInfo
SITL_DIR ?= $(BUILD_DIR)/sitl-run
# Debian's interpreter has what Tools/setup.sh installs (matplotlib, numpy); a python3 found
# first on PATH (pyenv, venv) may not.
PYTHON ?= $(shell [ -x /usr/bin/python3 ] && echo /usr/bin/python3 || echo python3)

.PHONY: all omnindt sitl test bench tsan asan fuzz check-howto fault-matrix soak setup configure clean

all: omnindt

setup:
	@bash Tools/setup.sh

configure: setup
	@cmake -S . -B $(BUILD_DIR) $(CMAKE_FLAGS) >/dev/null

# The SITL image: build/bin/omnindt
omnindt: configure
	@cmake --build $(BUILD_DIR) --target omnindt -j$(JOBS)

# The default SITL job: boot the image in lockstep, fly the reference experiment (two NDT
# cycles at the mock-up wall), shut down; then the measurement table recomputed from the
# flight's ULog, and the paths of the log and the inspection report. PLOTS=1 also draws the
# flight's figures (Tools/plot_flight) from the ULog. MISSION=sortie flies the bundled 10-point
# inspection plan without a pilot (ROMFS/sitl/sortie_job) and ends with the sortie report's path.
# MISSION=faults flies one cycle with faults injected from the job (ROMFS/sitl/fault_job).
MISSION ?= reference
SITL_JOB = $(if $(filter sortie,$(MISSION)),ROMFS/sitl/sortie_job,$(if $(filter faults,$(MISSION)),ROMFS/sitl/fault_job,ROMFS/sitl/default_job))
sitl: omnindt
	@case "$(MISSION)" in reference|sortie|faults) ;; *) echo "MISSION=$(MISSION): reference, sortie or faults"; exit 2;; esac
	@$(BUILD_DIR)/bin/omnindt -d $(SITL_DIR) -s $(SITL_JOB)
	@log=$$(ls -t $(SITL_DIR)/log/*/*.ulg | head -1); \
	  $(PYTHON) Tools/ndt_report/flight_summary.py "$$log" --report $(SITL_DIR)/inspection/report.jsonl; \
	  if [ "$(PLOTS)" = "1" ]; then \
	    $(PYTHON) Tools/plot_flight/plot_flight.py "$$log" && echo "plots: $${log%.ulg}_plots/"; \
	  fi
	@if [ "$(MISSION)" = "sortie" ]; then echo "sortie report: $(SITL_DIR)/inspection/sortie_report.html (and .json)"; fi

# Build everything and run every test (unit, functional, scenario, generator).
test: configure
	@cmake --build $(BUILD_DIR) -j$(JOBS)
	@cd $(BUILD_DIR) && ctest --output-on-failure -j$(JOBS) --timeout 600

# The fault matrix (test/sitl/fault_matrix_test.cpp) in one process, with its table; ctest runs
# the same rows one process each.
fault-matrix: configure
	@cmake --build $(BUILD_DIR) --target sitl_fault_matrix_test -j$(JOBS)
	@$(BUILD_DIR)/test/sitl/sitl_fault_matrix_test

# Soak: an hour of simulated flight (10 sorties, 30 NDT cycles, random faults) in the omnindt
# process; no crash, flat RSS, every cycle recorded (test/sitl/soak_test.cpp). A few minutes.
soak: configure
	@cmake --build $(BUILD_DIR) --target sitl_soak_test omnindt -j$(JOBS)
	@$(BUILD_DIR)/test/sitl/sitl_soak_test --gtest_also_run_disabled_tests --gtest_filter='DISABLED_Soak.*'

# Benchmarks print each figure beside its baseline from the same run, as ratios.
bench: configure
	@cmake --build $(BUILD_DIR) --target omnindt_benchmarks -j$(JOBS)
	@for b in $(BUILD_DIR)/bench/*; do [ -x "$$b" ] && "$$b" || exit 1; done

# The bus and executor tests under ThreadSanitizer.
tsan: setup
	@cmake -S . -B $(TSAN_DIR) -DCMAKE_BUILD_TYPE=Debug -DOMNINDT_TSAN=ON >/dev/null
	@cmake --build $(TSAN_DIR) --target uorb_test platform_test -j$(JOBS)
	@TSAN_OPTIONS="halt_on_error=1 second_deadlock_stack=1" $(TSAN_DIR)/lib/uorb/uorb_test
	@TSAN_OPTIONS="halt_on_error=1" $(TSAN_DIR)/lib/platform/platform_test

# The README's how-tos, run literally in a scratch copy of the tree: each must do what it says.
# The module how-to builds its own copy from nothing; the others use this build's image.
check-howto: omnindt
	@$(PYTHON) Tools/howto/check_howto.py "How to add a module" --fresh-build
	@$(PYTHON) Tools/howto/check_howto.py "How to add an airframe" --binaries $(BUILD_DIR)
	@$(PYTHON) Tools/howto/check_howto.py "How to add a scenario test" --binaries $(BUILD_DIR)

# The whole suite under AddressSanitizer (leaks on) + UndefinedBehaviorSanitizer (with
# float-cast-overflow) in a build tree of its own. Builds what the tests run (omnindt_tests), not
# the benchmarks. Every process writes its sanitizer reports to $(ASAN_DIR)/sanitizer-reports
# (child processes too, whose exit code a test might not look at); the target fails if any
# exists, and prints them. new_delete_type_mismatch=0: Debian's libfastrtps 2.9 deletes its own
# StatisticsReaderImpl through RTPSReader with the base's size (in DataReader teardown, every
# image and DDS test); not our code, and ASan cannot suppress that check per library. Much
# slower than `make test`: a nightly job, not CI (README).
ASAN_REPORTS = $(abspath $(ASAN_DIR))/sanitizer-reports
asan: setup
	@cmake -S . -B $(ASAN_DIR) -DCMAKE_BUILD_TYPE=Debug -DOMNINDT_ASAN=ON >/dev/null
	@cmake --build $(ASAN_DIR) --target omnindt_tests -j$(JOBS)
	@rm -rf $(ASAN_REPORTS) && mkdir -p $(ASAN_REPORTS)
	@cd $(ASAN_DIR) && rc=0; \
	  ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:strict_string_checks=1:new_delete_type_mismatch=0:log_path=$(ASAN_REPORTS)/asan" \
	  UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1:log_path=$(ASAN_REPORTS)/ubsan" \
	  ctest --output-on-failure -j$(JOBS) --timeout 1800 $(CTEST_ARGS) || rc=$$?; \
	  if [ -n "$$(ls -A $(ASAN_REPORTS))" ]; then \
	    echo "sanitizer reports in $(ASAN_REPORTS):"; head -n 60 $(ASAN_REPORTS)/*; exit 1; \
	  fi; exit $$rc

# The libFuzzer targets (test/fuzz) in a clang build tree of their own, with ASan + UBSan
# (float-cast-overflow too), each run until FUZZ_RUNS executions or FUZZ_SECONDS, whichever comes
# first, then a table of executions per target; any crash, report or timeout fails. FUZZ_TARGETS
# picks some ("shell urdf"); the short pass, which CI runs, is FUZZ_SECONDS=20 FUZZ_RUNS=-1; the full
# run is a nightly job (README "Fuzzing"). The default cap lets the slowest target (boot_script, ~265 exec/s on this
# two-core machine under load) reach 1 M; the fast ones stop at 1 M within seconds.
FUZZ_SECONDS ?= 4800
FUZZ_RUNS ?= 1000000
FUZZ_TARGETS ?=
fuzz: setup
	@cmake -S . -B $(FUZZ_DIR) -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=Debug -DOMNINDT_FUZZ=ON >/dev/null
	@cmake --build $(FUZZ_DIR) --target omnindt_fuzzers -j$(JOBS)
	@test/fuzz/run_fuzzers.sh $(FUZZ_DIR) $(FUZZ_SECONDS) $(FUZZ_RUNS) $(FUZZ_TARGETS)

clean:
	rm -rf $(BUILD_DIR) $(TSAN_DIR) $(ASAN_DIR) $(FUZZ_DIR)
