# exohaptics: one entry point.
#   make [BOARD=sim|isu_haptic] [image|run|test|bench|latency|fuzz|flash|dyngen|eds|frames|experiments|clean|deps]
# `make` alone is `make BOARD=sim image`. Objects go to build/<board>/ (build/<board>-san/ with
# SANITIZE=1), the board-independent firmware's to build/common/, host tools to build/host/.
# Everything is -j safe.

# Parallel by default: a `make` without -j uses every core (and says so once). An explicit -jN
# or MAKEFLAGS wins.
NPROC := $(shell nproc 2>/dev/null || echo 2)
ifeq ($(filter -j%,$(MAKEFLAGS)),)
ifeq ($(MAKELEVEL),0)
MAKEFLAGS += -j$(NPROC)
$(info make: $(NPROC) parallel jobs (override with -jN))
endif
endif

BOARD    ?= sim
SANITIZE ?= 0
BUILD    ?= build
V        ?= 0

ifeq ($(filter $(BOARD),sim isu_haptic),)
$(error unknown BOARD '$(BOARD)': use sim or isu_haptic)
endif

SANSUFFIX := $(if $(filter 1,$(SANITIZE)),-san,)
B   := $(BUILD)/$(BOARD)$(SANSUFFIX)
HB  := $(BUILD)/host$(SANSUFFIX)
# The firmware below the app includes no board (tests/support/layer_check.py): compiled once, for
# every board and the host tools.
CB  := $(BUILD)/common$(SANSUFFIX)

include boards/$(BOARD)/board.mk

Q := $(if $(filter 1,$(V)),,@)
CXX      ?= g++
# ccache when it is installed (not required). The compile lines use relative paths, so with the
# directory left out of the hash two checkouts of the tree share one cache.
CCACHE   := $(shell command -v ccache 2>/dev/null)
ifneq ($(CCACHE),)
ifeq ($(origin CXX),default)
CXX := $(CCACHE) g++
endif
export CCACHE_NOHASHDIR := 1
endif
PYTHON   := /usr/bin/python3
PKGS_CFLAGS :=
CPPFLAGS := -I. -isystem /usr/include/eigen3 -MMD -MP
OPT      ?= -O2 -g
WARN     := -Wall -Wextra -Werror -Wshadow -Wnon-virtual-dtor -Wcast-align
# Register and fixed-point code is where silent narrowing bites: -Wconversion there.
WARN_STRICT := -Wconversion -Wsign-conversion
SANFLAGS :=
ifeq ($(SANITIZE),1)
# vptr needs RTTI in every object: the firmware (linked into host tools and tests) has none.
SANFLAGS := -fsanitize=address,undefined -fno-sanitize=vptr -fno-omit-frame-pointer -fno-sanitize-recover=undefined
endif
# Firmware: no exceptions, no RTTI. Host tools and tests may use exceptions.
FW_CXXFLAGS   := -std=c++20 $(OPT) $(WARN) -fno-exceptions -fno-rtti -fno-asynchronous-unwind-tables $(SANFLAGS)
HOST_CXXFLAGS := -std=c++20 $(OPT) $(WARN) $(SANFLAGS)
BOARD_INC := -Iboards/$(BOARD)
# The malloc family is wrapped so that firmware/core/alloc_guard.cpp counts every allocation.
WRAP_LDFLAGS := -Wl,--wrap=malloc -Wl,--wrap=calloc -Wl,--wrap=realloc -Wl,--wrap=free

# ---------------------------------------------------------------------------- sources
FW_LIB_DIRS := firmware/core firmware/ports $(wildcard firmware/drivers/*) firmware/control firmware/exec firmware/link
FW_LIB_SRCS := $(sort $(foreach d,$(FW_LIB_DIRS),$(wildcard $(d)/*.cpp)))
BOARD_SRCS  := $(sort $(wildcard boards/$(BOARD)/*.cpp boards/$(BOARD)/*/*.cpp))
APP_SRCS    := $(sort $(filter-out firmware/app/main.cpp,$(wildcard firmware/app/*.cpp)))
MAIN_SRC    := firmware/app/main.cpp

FW_COMMON_OBJS := $(patsubst %.cpp,$(CB)/obj/%.o,$(FW_LIB_SRCS))
FW_OBJS    := $(FW_COMMON_OBJS) $(patsubst %.cpp,$(B)/obj/%.o,$(BOARD_SRCS) $(APP_SRCS))
MAIN_OBJ   := $(B)/obj/firmware/app/main.o
FW_LIB     := $(B)/libexohaptics.a
IMAGE      := $(B)/exohaptics

# Host tools: every host_tools/<tool>/*.cpp except main files goes into libhost; hapticctl's
# main links it with the board-independent firmware code it shares (link codec, control laws).
HOST_SRCS      := $(sort $(filter-out %/main.cpp,$(wildcard host_tools/*/*.cpp)))
HOST_OBJS      := $(patsubst %.cpp,$(HB)/obj/%.o,$(HOST_SRCS))
HOST_FW_SRCS   := $(sort $(foreach d,firmware/core firmware/control firmware/link,$(wildcard $(d)/*.cpp)))
HOST_FW_OBJS   := $(patsubst %.cpp,$(CB)/obj/%.o,$(HOST_FW_SRCS))
HOST_LIB       := $(HB)/libhost.a
HOST_FW_LIB    := $(HB)/libfw_shared.a
HAPTICCTL      := $(HB)/hapticctl
HOST_LDLIBS    := -lpng -lm

# Tests: one GoogleTest binary per tests/unit/*.cpp; support code (port mock) shared.
TEST_SRCS    := $(sort $(wildcard tests/unit/*.cpp))
TEST_SUP_SRCS:= $(sort $(wildcard tests/support/*.cpp))
TEST_BINS    := $(patsubst tests/unit/%.cpp,$(B)/tests/%,$(TEST_SRCS))
TEST_SUP_OBJS:= $(patsubst %.cpp,$(B)/obj/%.o,$(TEST_SUP_SRCS))
# The allocation guard defines the __wrap_ symbols: linked as an object, never left in an archive.
GUARD_OBJ    := $(CB)/obj/firmware/core/alloc_guard.o
HGUARD_OBJ   := $(GUARD_OBJ)
TEST_LDLIBS  := -lgmock -lgtest -lgtest_main -lpthread -lorocos-kdl -lpng -lm
INTEG_TESTS  := $(sort $(wildcard tests/integration/*.sh tests/integration/*.py))
BENCH_SRCS   := $(sort $(wildcard tests/bench/*.cpp))
BENCH_BINS   := $(patsubst tests/bench/%.cpp,$(B)/bench/%,$(BENCH_SRCS))
FUZZ_SRCS    := $(sort $(wildcard tests/fuzz/*.cpp))
FUZZ_SECONDS ?= 10

# ---------------------------------------------------------------------------- packages
DEB_PKGS := g++ clang libclang-rt-14-dev make binutils libgtest-dev libgmock-dev libbenchmark-dev \
            libeigen3-dev liborocos-kdl-dev libtomlplusplus-dev libpng-dev \
            python3 python3-sympy python3-can python3-serial can-utils python3-matplotlib python3-numpy cmake rt-tests
DEPS_STAMP := $(BUILD)/.deps-ok

.PHONY: all image run test test-build bench latency fuzz flash dyngen eds frames clean deps host help sizes \
        image-relink check-generated bench-sim-vs-base sim-logs-same experiments experiments-doc safety-doc sim-steps-doc fuzz-long mutate
.DEFAULT_GOAL := image
.SECONDARY:
all: image host

help:
	@sed -n '1,5p' Makefile

# `make deps` installs what is missing and does nothing when everything is there.
deps:
	@missing=""; for p in $(DEB_PKGS); do \
	  dpkg-query -W -f='$${Status}\n' $$p 2>/dev/null | grep -q 'install ok installed' || missing="$$missing $$p"; \
	done; \
	if [ -z "$$missing" ]; then echo "deps: all $(words $(DEB_PKGS)) packages installed"; \
	else echo "deps: installing$$missing"; \
	  SUDO=""; [ "$$(id -u)" = 0 ] || SUDO=sudo; \
	  $$SUDO apt-get update -qq && DEBIAN_FRONTEND=noninteractive $$SUDO apt-get install -y -qq --no-install-recommends $$missing >/dev/null \
	  && echo "deps: done"; fi
	@mkdir -p $(BUILD) && touch $(DEPS_STAMP)

# Called by run and test: cheap when the stamp is newer than this Makefile.
$(DEPS_STAMP): Makefile
	@$(MAKE) --no-print-directory deps

# ---------------------------------------------------------------------------- compile rules
# Firmware and board code: no exceptions/RTTI, strict conversions in ports, drivers and core.
# Below the app no board is on the include path: one object for every board and the host tools.
$(CB)/obj/firmware/%.o: firmware/%.cpp | $(DEPS_STAMP)
	@mkdir -p $(@D)
	@$(if $(filter 1,$(V)),,echo "  CXX   $<")
	$(Q)$(CXX) $(CPPFLAGS) $(FW_CXXFLAGS) $(if $(filter firmware/core/% firmware/ports/% firmware/drivers/%,$<),$(WARN_STRICT)) -c $< -o $@

# The app: the composition root, compiled per board (it includes board.hpp).
$(B)/obj/firmware/%.o: firmware/%.cpp | $(DEPS_STAMP)
	@mkdir -p $(@D)
	@$(if $(filter 1,$(V)),,echo "  CXX   $<")
	$(Q)$(CXX) $(CPPFLAGS) $(BOARD_INC) $(FW_CXXFLAGS) -c $< -o $@

$(B)/obj/boards/%.o: boards/%.cpp | $(DEPS_STAMP)
	@mkdir -p $(@D)
	@$(if $(filter 1,$(V)),,echo "  CXX   $<")
	$(Q)$(CXX) $(CPPFLAGS) $(BOARD_INC) $(FW_CXXFLAGS) -c $< -o $@

$(B)/obj/tests/%.o: tests/%.cpp | $(DEPS_STAMP)
	@mkdir -p $(@D)
	@$(if $(filter 1,$(V)),,echo "  CXX   $<")
	$(Q)$(CXX) $(CPPFLAGS) $(BOARD_INC) $(HOST_CXXFLAGS) -c $< -o $@

# The unit tests and their support code at TEST_OPT: -O1 -g1 costs 40-45 % less compile time than
# -O2 -g (test_clay_ffd 11 s of CPU instead of 20 s) and keeps line numbers in backtraces; the
# code under test is the firmware's -O2 archive (and its FP results are the same at any -O: no
# -ffast-math, no FMA contraction under -std=c++20). `make TEST_OPT='-O0 -g'` for a debugger.
# The benchmarks (tests/bench) stay at OPT.
TEST_OPT ?= -O1 -g1
TEST_CXXFLAGS := -std=c++20 $(TEST_OPT) $(WARN) $(SANFLAGS)
$(patsubst %.cpp,$(B)/obj/%.o,$(TEST_SRCS) $(TEST_SUP_SRCS)): $(B)/obj/%.o: %.cpp | $(DEPS_STAMP)
	@mkdir -p $(@D)
	@$(if $(filter 1,$(V)),,echo "  CXX   $<")
	$(Q)$(CXX) $(CPPFLAGS) $(BOARD_INC) $(TEST_CXXFLAGS) -c $< -o $@

$(HB)/obj/host_tools/%.o: host_tools/%.cpp | $(DEPS_STAMP)
	@mkdir -p $(@D)
	@$(if $(filter 1,$(V)),,echo "  CXX   $<")
	$(Q)$(CXX) $(CPPFLAGS) $(HOST_CXXFLAGS) -c $< -o $@

# ---------------------------------------------------------------------------- the image
$(FW_LIB): $(FW_OBJS)
	@mkdir -p $(@D)
	$(Q)rm -f $@ && ar rcs $@ $^

# A static ELF through linker/exohaptics.ld, with a link map and a size report beside it.
# (With SANITIZE=1 the link is dynamic, as the sanitizer runtimes need; the script still applies.)
LINK_STATIC := $(if $(filter 1,$(SANITIZE)),,-static -Wl,--gc-sections)
IMAGE_LINK  = $(LINK_STATIC) $(WRAP_LDFLAGS) -Wl,-T,linker/exohaptics.ld -Wl,--defsym=EXO_RAM_BUDGET=$(RAM_BUDGET)

$(IMAGE): $(MAIN_OBJ) $(FW_LIB) linker/exohaptics.ld boards/$(BOARD)/board.mk
	@$(if $(filter 1,$(V)),,echo "  LD    $@")
	$(Q)$(CXX) $(FW_CXXFLAGS) $(MAIN_OBJ) $(FW_LIB) $(IMAGE_LINK) -Wl,-Map,$(basename $@).map $(BOARD_LDLIBS) -o $@
	$(Q)linker/size_report.sh $@ $$(($(RAM_BUDGET))) | tee $(B)/exohaptics.size

image: $(IMAGE)

# Relink the image to IMAGE_OUT with another RAM_BUDGET (used by the linker-budget test).
IMAGE_OUT ?= $(B)/exohaptics-relink
image-relink: $(MAIN_OBJ) $(FW_LIB)
	$(Q)$(CXX) $(FW_CXXFLAGS) $(MAIN_OBJ) $(FW_LIB) $(IMAGE_LINK) $(BOARD_LDLIBS) -o $(IMAGE_OUT)

sizes: $(IMAGE)
	@cat $(B)/exohaptics.size

# ---------------------------------------------------------------------------- host tools
$(HOST_LIB): $(HOST_OBJS)
	@mkdir -p $(@D)
	$(Q)rm -f $@ && ar rcs $@ $^

$(HOST_FW_LIB): $(HOST_FW_OBJS)
	@mkdir -p $(@D)
	$(Q)rm -f $@ && ar rcs $@ $^

$(HAPTICCTL): $(HB)/obj/host_tools/hapticctl/main.o $(HGUARD_OBJ) $(HOST_LIB) $(HOST_FW_LIB)
	@$(if $(filter 1,$(V)),,echo "  LD    $@")
	$(Q)$(CXX) $(HOST_CXXFLAGS) $^ $(WRAP_LDFLAGS) $(HOST_LDLIBS) -o $@

# claysim: the clay in a host-only closed loop (host_tools/clay/main.cpp, docs/clay.md).
CLAYSIM := $(HB)/claysim
$(CLAYSIM): $(HB)/obj/host_tools/clay/main.o $(HOST_LIB) $(HOST_FW_LIB)
	@$(if $(filter 1,$(V)),,echo "  LD    $@")
	$(Q)$(CXX) $(HOST_CXXFLAGS) $^ $(WRAP_LDFLAGS) $(HOST_LDLIBS) -o $@

host: $(HAPTICCTL) $(CLAYSIM)

# ---------------------------------------------------------------------------- tests
$(B)/tests/%: $(B)/obj/tests/unit/%.o $(TEST_SUP_OBJS) $(GUARD_OBJ) $(FW_LIB) $(HOST_LIB)
	@mkdir -p $(@D)
	@$(if $(filter 1,$(V)),,echo "  LD    $@")
	$(Q)$(CXX) $(HOST_CXXFLAGS) $< $(TEST_SUP_OBJS) $(GUARD_OBJ) $(HOST_LIB) $(FW_LIB) $(WRAP_LDFLAGS) $(TEST_LDLIBS) $(BOARD_LDLIBS) -o $@

# ctest runs a CTestTestfile.cmake written here: one entry per unit binary and per
# integration script, so the summary counts every suite. A script with a line "# ctest:
# RUN_SERIAL" runs alone: it runs the image on the real-time clock, and a CPU shared with the
# other suites makes it miss ticks (the sim's plant runs on while a tick is late).
# ctest starts the serial ones when nothing else runs, i.e. after all the others; among those
# it starts the costliest first. A fresh build has no cost data of its own (ctest keeps it in
# Testing/Temporary after a run), so tests/ctest_costs.txt gives the long ones their measured
# seconds: started first, they do not end the parallel part with one core idle.
CTEST_COSTS := tests/ctest_costs.txt
$(B)/tests/CTestTestfile.cmake: $(TEST_BINS) $(INTEG_TESTS) $(CTEST_COSTS) Makefile
	@mkdir -p $(@D)
	@{ for t in $(notdir $(TEST_BINS)); do \
	     echo "add_test($$t \"$(CURDIR)/$(B)/tests/$$t\" --gtest_color=no)"; \
	     c=$$(sed -n "s/^$$t \([0-9.]*\).*/\1/p" $(CTEST_COSTS)); \
	     echo "set_tests_properties($$t PROPERTIES $${c:+COST $$c }TIMEOUT 300 WORKING_DIRECTORY \"$(CURDIR)\" ENVIRONMENT \"EXO_ROOT=$(CURDIR)\")"; done; \
	   for s in $(INTEG_TESTS); do n=$$(basename $$s); n=$${n%.*}; \
	     case $$s in *.py) r=$(PYTHON);; *) r=/bin/bash;; esac; \
	     echo "add_test(integ_$$n $$r \"$(CURDIR)/$$s\")"; \
	     ser=; grep -q '^# ctest: RUN_SERIAL' $$s && ser="RUN_SERIAL TRUE "; \
	     c=$$(sed -n "s/^integ_$$n \([0-9.]*\).*/\1/p" $(CTEST_COSTS)); \
	     echo "set_tests_properties(integ_$$n PROPERTIES $${ser}$${c:+COST $$c }TIMEOUT 600 ENVIRONMENT \"EXO_ROOT=$(CURDIR);EXO_BUILD=$(CURDIR)/$(B);EXO_HOST_BUILD=$(CURDIR)/$(HB);EXO_BOARD=$(BOARD);EXO_PYTHON=$(PYTHON);EXO_ISU_BUILD=$(CURDIR)/$(BUILD)/isu_haptic$(SANSUFFIX);EXO_SANITIZE=$(SANITIZE)\")"; \
	   done; } > $@

# The tests also install and relink the rig's image: build it first (its own build folder). The
# shared objects and this board's image first, so the two makes never write the same file.
OTHER_IMAGE := $(BUILD)/isu_haptic$(SANSUFFIX)/exohaptics
.PHONY: other-image
other-image: $(FW_COMMON_OBJS) $(IMAGE) | $(DEPS_STAMP)
	@$(MAKE) --no-print-directory BOARD=isu_haptic SANITIZE=$(SANITIZE) image

test-build: $(TEST_BINS) $(BENCH_BINS) $(IMAGE) $(HAPTICCTL) $(CLAYSIM) $(B)/tests/CTestTestfile.cmake other-image

CTEST_J ?= $(NPROC)
test: test-build
	@cd $(B)/tests && ctest -j$(CTEST_J) --output-on-failure $(CTEST_ARGS)

check-generated:
	@$(PYTHON) host_tools/dyngen/check_fresh.py

# docs/safety.md's generated tables (the fault table, the fault matrix's measured detection times;
# the mutation and fuzzing sections from tests/mutate/results.tsv and tests/fuzz/long_results.tsv).
safety-doc: $(B)/tests/test_fault_matrix
	EXO_REGEN_DOCS=1 $(B)/tests/test_fault_matrix --gtest_brief=1
	$(PYTHON) tests/guards/safety_sections.py --write docs/safety.md

# docs/sim.md's table of the error each plant step adds against a 10x finer run.
sim-steps-doc: $(B)/tests/test_sim_steps
	EXO_REGEN_DOCS=1 $(B)/tests/test_sim_steps --gtest_brief=1

dyngen:
	$(PYTHON) host_tools/dyngen/puma_dyngen.py --out firmware/control/puma_abbrev_dynamics.hpp

# docs/frames.png: the kinematic chain at the working pose (checked fresh by integ_frames_fresh).
frames:
	$(PYTHON) host_tools/frames/draw_frames.py --out docs/frames.png

# ---------------------------------------------------------------------------- experiments
# The dissertation figure by figure (experiments/*.toml, docs/experiments.md): every scenario
# through the image in lockstep, the analyses through hapticctl, pictures and report.md under
# build/experiments/. EXPERIMENTS_ARGS e.g. --only fig5_6 or --no-plots.
EXPERIMENTS_ARGS ?=
EXPERIMENTS_RUN = $(PYTHON) host_tools/experiments/run.py --image $(IMAGE) --host-build $(HB) --out $(BUILD)/experiments \
                  --jobs $(NPROC) $(EXPERIMENTS_ARGS)
experiments: $(IMAGE) $(HAPTICCTL) $(CLAYSIM) | $(DEPS_STAMP)
	@$(if $(filter sim,$(BOARD)),,echo "experiments: the figures run on the sim board (BOARD=sim)"; exit 2)
	@$(EXPERIMENTS_RUN) --check-doc docs/experiments.md

# Rewrites docs/experiments.md from a fresh run (commit it with the change that moved a number).
experiments-doc: $(IMAGE) $(HAPTICCTL) $(CLAYSIM) | $(DEPS_STAMP)
	@$(if $(filter sim,$(BOARD)),,echo "experiments: the figures run on the sim board (BOARD=sim)"; exit 2)
	@$(EXPERIMENTS_RUN) --write-doc docs/experiments.md

# The EDS (CiA 306) of this board, and the committed generated files (the rig's EDS in docs/,
# docs/link.md's object table), all from firmware/link/od_table.hpp.
eds: $(HAPTICCTL)
	@mkdir -p $(B)
	$(HAPTICCTL) eds --board $(BOARD) > $(B)/exohaptics.eds
	@echo "eds: $(B)/exohaptics.eds"
	$(Q)$(PYTHON) host_tools/hapticctl/od_docs.py --hapticctl $(HAPTICCTL) --write

# ---------------------------------------------------------------------------- benchmarks
# Host code first: it uses firmware/control and firmware/link (static libraries resolve left to right).
$(B)/bench/%: $(B)/obj/tests/bench/%.o $(GUARD_OBJ) $(HOST_LIB) $(FW_LIB)
	@mkdir -p $(@D)
	$(Q)$(CXX) $(HOST_CXXFLAGS) $^ $(WRAP_LDFLAGS) -lbenchmark -lpthread -lorocos-kdl -lpng -lm $(BOARD_LDLIBS) -o $@

bench: $(BENCH_BINS) $(IMAGE)
	@set -e; for b in $(BENCH_BINS); do echo "== $$b"; $$b --benchmark_min_time=0.2 $(BENCH_ARGS); done
	@$(PYTHON) tests/bench/summary.py --image $(IMAGE) --bench-puma $(B)/bench/bench_puma

# BM_Sim10sImageLockstep here and at a base commit (default c903888, issue 15's baseline), built
# in a temporary worktree under $(BUILD)/ and measured alternately in the same run; prints both
# real-time factors and the ratio. SIM_VS_BASE_ARGS e.g. --base <commit> --rounds 5 --copies 3 --min-time 2.
SIM_VS_BASE_ARGS ?=
bench-sim-vs-base: | $(DEPS_STAMP)
	@BUILD=$(BUILD) PYTHON=$(PYTHON) tests/bench/sim_vs_base.sh $(SIM_VS_BASE_ARGS)

# Every shipped scenario through this tree's image and a base commit's (default HEAD, built in a
# temporary worktree under $(BUILD)/), their logs compared byte for byte (tests/bench/logs_same.py):
# how a speed-up shows it changed no result. LOGS_SAME_ARGS e.g. --base <commit>.
LOGS_SAME_ARGS ?=
sim-logs-same: $(IMAGE) | $(DEPS_STAMP)
	@$(if $(filter sim,$(BOARD)),,echo "sim-logs-same: the scenarios run on the sim board (BOARD=sim)"; exit 2)
	@BUILD=$(BUILD) $(PYTHON) tests/bench/logs_same.py --image-b $(IMAGE) $(LOGS_SAME_ARGS)

# The image's wake latency against cyclictest's, back to back on the same clock settings
# (tests/bench/latency.py; LATENCY_ARGS e.g. --seconds 30 --cpu 1).
LATENCY_ARGS ?=
latency: $(IMAGE) | $(DEPS_STAMP)
	@$(PYTHON) tests/bench/latency.py --image $(IMAGE) $(LATENCY_ARGS)

# ---------------------------------------------------------------------------- fuzzing (clang, libFuzzer)
FB := $(BUILD)/fuzz
FUZZ_BINS := $(patsubst tests/fuzz/%.cpp,$(FB)/%,$(FUZZ_SRCS))
# The link pieces and what they use (the scene upload runs control::validate), compiled once with
# the fuzzers' instrumentation into one archive every target links (ccache'd when installed).
FUZZ_FW_SRCS := $(filter-out firmware/core/alloc_guard.cpp,$(sort $(wildcard firmware/core/*.cpp firmware/link/*.cpp) firmware/control/scene.cpp))
# What a target needs beyond them: the TOML parser; the link task (app units: the sim board's
# header names the board).
FUZZ_TOML_SRCS := firmware/control/scene_toml.cpp
FUZZ_EXTRA_fuzz_scene_toml := $(FUZZ_TOML_SRCS)
FUZZ_EXTRA_fuzz_link_rx := $(addprefix firmware/app/,link_task.cpp link_frames.cpp link_od.cpp link_tpdo.cpp link_transport.cpp)
FUZZ_EXTRA_OBJS_fuzz_scene_toml := $(patsubst %.cpp,$(FB)/obj/%.o,$(FUZZ_EXTRA_fuzz_scene_toml))
FUZZ_EXTRA_OBJS_fuzz_link_rx := $(patsubst %.cpp,$(FB)/obj/%.o,$(FUZZ_EXTRA_fuzz_link_rx))
FUZZ_SAN := -fsanitize=address,undefined
FUZZ_CXX := $(if $(CCACHE),$(CCACHE) clang++,clang++)
FUZZ_CXXFLAGS := -std=c++20 -O1 -g $(FUZZ_SAN) -fsanitize=fuzzer-no-link -I. -Iboards/sim -isystem /usr/include/eigen3 -MMD -MP
FUZZ_LIB := $(FB)/libfuzzfw.a
$(FB)/obj/%.o: %.cpp | $(DEPS_STAMP)
	@mkdir -p $(@D)
	@$(if $(filter 1,$(V)),,echo "  CXX   $< (fuzz)")
	$(Q)$(FUZZ_CXX) $(FUZZ_CXXFLAGS) -c $< -o $@
$(FUZZ_LIB): $(patsubst %.cpp,$(FB)/obj/%.o,$(FUZZ_FW_SRCS))
	$(Q)rm -f $@ && ar rcs $@ $^
.SECONDEXPANSION:
$(FB)/%: $(FB)/obj/tests/fuzz/%.o $$(FUZZ_EXTRA_OBJS_$$*) $(FUZZ_LIB)
	@echo "  LD    $@"
	$(Q)clang++ $(FUZZ_SAN) -fsanitize=fuzzer $^ -o $@

# Seed corpora made by the codecs from scenes/*.toml (tests/fuzz/seeds/make_seeds.cpp): valid
# scene blobs (magic, version, CRC), SDO requests of the whole table, SLCAN sessions.
FUZZ_SEEDS := $(FB)/seeds
$(FB)/make_seeds: $(FB)/obj/tests/fuzz/seeds/make_seeds.o $(FB)/obj/$(FUZZ_TOML_SRCS:.cpp=.o) $(FUZZ_LIB)
	$(Q)clang++ $(FUZZ_SAN) -fsanitize=fuzzer-no-link $^ -o $@
$(FUZZ_SEEDS)/.stamp: $(FB)/make_seeds $(wildcard scenes/*.toml)
	$(Q)rm -rf $(FUZZ_SEEDS) && $(FB)/make_seeds scenes $(FUZZ_SEEDS) && touch $@

# A crash fails the target (the log is kept beside the corpus). The seeds are read, new inputs
# go to build/fuzz/corpus/<target>.
fuzz: $(FUZZ_BINS) $(FUZZ_SEEDS)/.stamp
	@set -e; for f in $(FUZZ_BINS); do n=$$(basename $$f); echo "== fuzz $$f ($(FUZZ_SECONDS) s)"; \
	  mkdir -p $(FB)/corpus/$$n $(FUZZ_SEEDS)/$$n; \
	  if $$f -max_total_time=$(FUZZ_SECONDS) -print_final_stats=1 $(FB)/corpus/$$n $(FUZZ_SEEDS)/$$n > $(FB)/$$n.log 2>&1; then \
	    tail -n 3 $(FB)/$$n.log; else tail -n 30 $(FB)/$$n.log; echo "fuzz: $$n FAILED (log $(FB)/$$n.log)"; exit 1; fi; done

# FUZZ_RUNS inputs per target (10^7), then the scene decoder's line and region coverage over the
# corpus (llvm-cov); the figures go to tests/fuzz/long_results.tsv and docs/safety.md, also when a
# target failed or was stopped (FUZZ_DEADLINE=HH:MM, UTC: every target still running stops then).
FUZZ_RUNS ?= 10000000
FUZZ_COV_FLAGS := -std=c++20 -O1 -g -fsanitize=fuzzer -fprofile-instr-generate -fcoverage-mapping -I. -isystem /usr/include/eigen3
$(FB)/cov/fuzz_frames: tests/fuzz/fuzz_frames.cpp $(FUZZ_FW_SRCS) | $(DEPS_STAMP)
	@mkdir -p $(@D)
	$(Q)clang++ $(FUZZ_COV_FLAGS) $< $(FUZZ_FW_SRCS) -o $@
fuzz-long: $(FUZZ_BINS) $(FUZZ_SEEDS)/.stamp $(FB)/cov/fuzz_frames
	@rc=0; $(PYTHON) tests/fuzz/long.py --build $(FB) --runs $(FUZZ_RUNS) --results tests/fuzz/long_results.tsv \
	  $(if $(FUZZ_DEADLINE),--deadline $(FUZZ_DEADLINE)) $(FUZZ_BINS) || rc=$$?; \
	  $(PYTHON) tests/guards/safety_sections.py --write docs/safety.md; exit $$rc

# ---------------------------------------------------------------------------- mutation testing
# The safety mutations of tests/mutate/mutations.toml, one at a time in a copy of the committed
# tree under build/mutate (never this checkout): each must fail one of its unit tests. The
# verdicts go to tests/mutate/results.tsv and docs/safety.md. Not part of `make test` (minutes);
# integ_guards_fresh checks the list's well-formedness and the doc's freshness there.
mutate: | $(DEPS_STAMP)
	@$(PYTHON) tests/mutate/run.py --board $(BOARD) --jobs $(NPROC)
	@$(PYTHON) tests/guards/safety_sections.py --write docs/safety.md

# ---------------------------------------------------------------------------- run and install
RUN_ARGS ?=
run: $(IMAGE) $(HAPTICCTL)
	@host_tools/demo.sh $(IMAGE) $(HAPTICCTL) $(RUN_ARGS)

DESTDIR ?= $(BUILD)/dest
PREFIX  ?= /opt/exohaptics
flash: $(IMAGE)
	install -D -m 0755 $(IMAGE) $(DESTDIR)$(PREFIX)/bin/exohaptics
	install -D -m 0644 boards/$(BOARD)/exohaptics.service $(DESTDIR)/etc/systemd/system/exohaptics.service
	install -D -m 0644 boards/$(BOARD)/99-exohaptics.conf $(DESTDIR)/etc/security/limits.d/99-exohaptics.conf
	@echo "installed $(BOARD) image and unit under $(DESTDIR)"

clean:
	rm -rf $(BUILD)

# integ_link_fuzz runs `make fuzz`: its targets and seeds are built here, among the other
# compiles with make's jobs, instead of inside the test (where that make has no jobserver and
# builds one file at a time while ctest waits).
ifneq ($(shell command -v clang++ 2>/dev/null),)
test-build: $(FUZZ_BINS) $(FUZZ_SEEDS)/.stamp
endif

-include $(shell find $(BUILD) -name '*.d' 2>/dev/null)
