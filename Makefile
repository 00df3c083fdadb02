# fxdewarp - fixed-point fisheye dewarp.
#
# ---- change these -----------------------------------------------------
CROSS_COMPILE ?=
CFLAGS ?= -O2 -g
LDFLAGS ?=
PREFIX ?= /usr/local
DESTDIR ?=
# Program that runs target binaries; set for you for the aarch64-linux-gnu-
# and arm-linux-gnueabihf- cross builds (qemu-aarch64 / qemu-arm)
RUNNER ?=
# SANITIZE=1 builds everything with ASan + UBSan
SANITIZE ?= 0
# Optional parts, each auto|1|0 (auto: built where pkg-config finds it)
PNG ?= auto
V4L2 ?= auto
OPENCV ?= auto
# V=1 prints every command in full (by default one line a step)
V ?= 0
# STRICT=1 (CI): make check fails when an optional part a suite needs is
# off, or when a test skips and tests/skips-allowed.txt does not allow it
STRICT ?= 0
# -----------------------------------------------------------------------

include mk/config.mk

ifeq ($(origin CC),default)
CC = $(CROSS_COMPILE)gcc
endif
ifeq ($(origin AR),default)
AR = $(CROSS_COMPILE)ar
endif
ifeq ($(origin CXX),default)
CXX = $(CROSS_COMPILE)g++
endif
# The compiler of programs that run on the build machine (tests/opencv_ref)
HOST_CXX ?= g++

MACHINE := $(shell $(CC) -dumpmachine 2>/dev/null || echo unknown)
CC_VERSION := $(shell $(CC) -dumpversion 2>/dev/null)

# Cross builds: target libraries come from Debian multiarch, target binaries
# run under qemu-user called explicitly (no binfmt needed). The binaries run
# on the multiarch libc (libc6:arm64 / libc6:armhf, which the target cmocka
# pulls in), not with -L on the cross sysroot: under qemu 7.2 the
# sysroot's libc hangs (aarch64) or crashes (armhf) in a forked child.
ifneq ($(CROSS_COMPILE),)
PKG_CONFIG ?= PKG_CONFIG_LIBDIR=/usr/lib/$(MACHINE)/pkgconfig:/usr/share/pkgconfig pkg-config
ifeq ($(MACHINE),aarch64-linux-gnu)
RUNNER := $(if $(RUNNER),$(RUNNER),qemu-aarch64)
endif
ifeq ($(MACHINE),arm-linux-gnueabihf)
ARCH_CFLAGS ?= -mcpu=cortex-a7 -mfpu=neon-vfpv4 -mfloat-abi=hard
RUNNER := $(if $(RUNNER),$(RUNNER),qemu-arm)
endif
endif
PKG_CONFIG ?= pkg-config
ifeq ($(SANITIZE),1)
BUILD ?= build/$(MACHINE)-san
else
BUILD ?= build/$(MACHINE)
endif
# The configuration stamps (mk/config.mk); `make config` prints them.
CFG := $(BUILD)/config

VERSION := 0.1.0
SOMAJOR := 0

# Flags the build needs (not meant to be changed)
WARN := -Wall -Wextra -Werror -Wshadow -Wstrict-prototypes -Wmissing-prototypes \
        -Wpointer-arith -Wcast-align -Wwrite-strings -Wundef -Wvla
CORE_WARN := -Wconversion -Wsign-conversion
BASE_CFLAGS := -std=c99 -D_POSIX_C_SOURCE=200809L -D_DEFAULT_SOURCE -D_FILE_OFFSET_BITS=64 -Iinclude -Isrc -fPIC $(WARN)
# Header dependencies: each object's .d file, read back below
DEPFLAGS := -MMD -MP
ifeq ($(SANITIZE),1)
SAN := -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all
endif

# ---- optional parts: detection -------------------------------------------
ifeq ($(PNG),auto)
PNG := $(shell $(PKG_CONFIG) --exists libpng 2>/dev/null && echo 1 || echo 0)
endif
ifeq ($(PNG),1)
PNG_CFLAGS := -DFXD_HAVE_PNG=1 $(shell $(PKG_CONFIG) --cflags libpng)
PNG_LIBS := $(shell $(PKG_CONFIG) --libs libpng)
endif

# V4L2 capture (fxd-cam). Where pkg-config finds libv4l2 for the target
# (Debian: libv4l-dev; for a cross build the target's multiarch package),
# the library gets src/io/v4l2.c (include/fxdewarp/v4l2.h), fxd-cam is built
# and linked with -lv4l2 (so is the shared library, and fxdewarp.pc lists
# it in Libs.private), and the tests get test_cam and its fake capture and
# output devices, libv4l2 plugins built as $(BUILD)/tests/v4l2fake/
# fake_capture.so and fake_output.so. Without libv4l2 all of that is
# left out of the build (and removed from a build that had it).
ifeq ($(V4L2),auto)
V4L2 := $(shell $(PKG_CONFIG) --exists libv4l2 2>/dev/null && echo 1 || echo 0)
endif
ifeq ($(V4L2),1)
V4L2_CFLAGS := $(shell $(PKG_CONFIG) --cflags libv4l2)
V4L2_LIBS := $(shell $(PKG_CONFIG) --libs libv4l2)
# libv4l2 loads plugins from its libdir's libv4l/plugins only (test_cam binds over it)
V4L2_PLUGIN_DIR := $(shell $(PKG_CONFIG) --variable=libdir libv4l2)/libv4l/plugins
endif

# OpenCV (benchmark only). With OpenCV's C++ library (Debian: libopencv-dev,
# found with pkg-config opencv4 for the target), fxd-bench also times
# cv::remap: tools/bench_opencv.cpp is compiled with $(CXX), fxd-bench.o gets
# -DFXD_HAVE_OPENCV=1, and fxd-bench alone is linked with $(CXX) against
# opencv_imgproc and opencv_core. Nothing else sees OpenCV.
OPENCV_ASKED := $(OPENCV)
ifeq ($(OPENCV),auto)
OPENCV := $(shell $(PKG_CONFIG) --exists opencv4 2>/dev/null && command -v $(CXX) >/dev/null 2>&1 && echo 1 || echo 0)
endif
ifeq ($(OPENCV),1)
OPENCV_CFLAGS := $(patsubst -I%,-isystem %,$(shell $(PKG_CONFIG) --cflags opencv4))
OPENCV_LIBS := $(filter-out -lopencv_%,$(shell $(PKG_CONFIG) --libs opencv4)) -lopencv_imgproc -lopencv_core
endif

# OpenCV reference for the lens models (tests only). tests/opencv_ref.cpp
# prints cv::initUndistortRectifyMap and cv::fisheye::initUndistortRectifyMap
# / distortPoints values; the suite test_lens_opencv compares the lens models
# with them. It is an oracle that runs on the build machine, so it is built
# with the host's C++ compiler and OpenCV, for cross builds too (their
# test_lens_opencv, under qemu, starts it natively). Built where pkg-config
# finds the host's opencv4 (not when OPENCV=0 is asked for, even where the
# target has no OpenCV); never linked into anything.
ifneq ($(OPENCV_ASKED),0)
LENS_CV := $(shell pkg-config --exists opencv4 2>/dev/null && command -v $(HOST_CXX) >/dev/null 2>&1 && echo 1 || echo 0)
else
LENS_CV := 0
endif
ifeq ($(LENS_CV),1)
LENS_CV_CFLAGS := $(patsubst -I%,-isystem %,$(shell pkg-config --cflags opencv4))
LENS_CV_LIBS := $(filter-out -lopencv_%,$(shell pkg-config --libs opencv4)) -lopencv_calib3d -lopencv_imgproc -lopencv_core
endif

CMOCKA_CFLAGS := $(shell $(PKG_CONFIG) --cflags cmocka 2>/dev/null)
CMOCKA_LIBS := $(shell $(PKG_CONFIG) --libs cmocka 2>/dev/null || echo -lcmocka)

# Per-file flags of the SIMD kernels (src/core/remap_<arch>.c). Every file
# is compiled on every target and is empty unless it is for that target;
# only remap_avx2.c needs a flag beyond the target's baseline (x86-64 has
# SSE2, aarch64 and the armv7 ARCH_CFLAGS above have NEON). plan.c picks
# AVX2 at run time (CPUID), so nothing else may be built with -mavx2.
# With GCC remap_avx2.c is also scheduled before register allocation,
# pressure-aware (-fschedule-insns -fsched-pressure, when $(CC) takes them;
# docs/simd.md has the figures).
ifneq ($(filter x86_64-% amd64-%,$(MACHINE)),)
AVX2_CFLAGS := -mavx2 $(shell $(CC) -Werror -fschedule-insns -fsched-pressure -x c -c /dev/null \
                 -o /dev/null 2>/dev/null && echo -fschedule-insns -fsched-pressure)
endif

# ---- sources and products ---------------------------------------------------
CORE_SRC := $(sort $(wildcard src/core/*.c))
MODEL_SRC := $(sort $(wildcard src/model/*.c))
IO_SRC := $(sort $(wildcard src/io/*.c))
ifneq ($(V4L2),1)
IO_SRC := $(filter-out src/io/v4l2.c,$(IO_SRC))
endif
LIB_SRC := $(CORE_SRC) $(MODEL_SRC) $(IO_SRC)
LIB_OBJ := $(LIB_SRC:%.c=$(BUILD)/%.o)
TOOL_SRC := $(sort $(wildcard tools/fxd-*.c))
ifneq ($(V4L2),1)
TOOL_SRC := $(filter-out tools/fxd-cam.c,$(TOOL_SRC))
endif
TOOLS := $(TOOL_SRC:tools/%.c=$(BUILD)/bin/%)
TOOL_OBJ := $(TOOL_SRC:%.c=$(BUILD)/%.o)
TOOL_COMMON := $(sort $(wildcard tools/common/*.c))
TOOL_COMMON_OBJ := $(TOOL_COMMON:%.c=$(BUILD)/%.o)
# A tool built from several files: fxd-map's subcommands, one file each.
MAP_SRC := $(sort $(wildcard tools/map/*.c))
MAP_OBJ := $(MAP_SRC:%.c=$(BUILD)/%.o)
TEST_SRC := $(sort $(wildcard tests/test_*.c))
ifneq ($(V4L2),1)
TEST_SRC := $(filter-out tests/test_cam.c,$(TEST_SRC))
endif
TEST_BINS := $(TEST_SRC:tests/%.c=$(BUILD)/tests/%)
TEST_OBJ := $(TEST_SRC:%.c=$(BUILD)/%.o)
TEST_COMMON := $(sort $(wildcard tests/common/*.c))
TEST_COMMON_OBJ := $(TEST_COMMON:%.c=$(BUILD)/%.o)
ifeq ($(V4L2),1)
V4L2_FAKE := $(BUILD)/tests/v4l2fake/fake_capture.so $(BUILD)/tests/v4l2fake/fake_output.so
endif
ifeq ($(OPENCV),1)
BENCH_CV_OBJ := $(BUILD)/tools/bench_opencv.o
endif
ifeq ($(LENS_CV),1)
OPENCV_REF := $(BUILD)/tests/opencv_ref
endif

STATIC_LIB := $(BUILD)/lib/libfxdewarp.a
# The dense-only core (config.h FXD_DENSE_ONLY), a second build of the
# core's files with DENSE_CFLAGS, and its suite, which links it alone.
DENSE_CFLAGS := -DFXD_DENSE_ONLY=1
DENSE_DIR := $(BUILD)/dense
DENSE_OBJ := $(CORE_SRC:%.c=$(DENSE_DIR)/%.o)
DENSE_LIB := $(DENSE_DIR)/libfxdcore-dense.a
DENSE_TEST := $(DENSE_DIR)/tests/test_dense
SHARED_LIB := $(BUILD)/lib/libfxdewarp.so.$(VERSION)
SONAME := libfxdewarp.so.$(SOMAJOR)
PCFILE := $(BUILD)/fxdewarp.pc

ALL_CFLAGS = $(BASE_CFLAGS) $(ARCH_CFLAGS) $(SAN) $(CFLAGS)
LIBS := $(PNG_LIBS) -lm

# ---- configuration stamps (mk/config.mk) -----------------------------------
# One stamp a part of the configuration; each rule below lists the stamps
# of what it uses, so a change rebuilds exactly what it affects.
#   cc      compiler, its version and target, the C flags  -> every C object
#   arch    the SIMD kernels' own flags                     -> remap_avx2.o
#   cmocka  cmocka's flags                                  -> the suites
#   dense   the dense-only core's knobs                      -> $(DENSE_DIR)
#   link    LDFLAGS and the link flags                      -> every program and the shared library
#   png     libpng found, its flags                         -> png.o, every link, fxdewarp.pc
#   v4l2    libv4l2 found, its flags, plugin directory      -> the library's members, fxd-cam,
#                                                              test_cam, test_badinput, the fakes
#   opencv  OpenCV for fxd-bench, $(CXX)                    -> fxd-bench
#   lenscv  the host OpenCV reference                       -> tests/opencv_ref
#   install PREFIX and VERSION                              -> fxdewarp.pc
# A part that is turned off also removes what it built (its STALE list).
CFG_cc := cc: $(CC) $(CC_VERSION) $(MACHINE) | $(ALL_CFLAGS) | $(DEPFLAGS) | core $(CORE_WARN)
CFG_arch := arch: $(AVX2_CFLAGS)
CFG_cmocka := cmocka: $(CMOCKA_CFLAGS) | $(CMOCKA_LIBS)
CFG_link := link: $(CC) | $(ARCH_CFLAGS) $(SAN) $(LDFLAGS) | -lm -lpthread
CFG_png := png: PNG=$(PNG) | $(PNG_CFLAGS) | $(PNG_LIBS)
CFG_v4l2 := v4l2: V4L2=$(V4L2) | $(V4L2_CFLAGS) | $(V4L2_LIBS) | $(V4L2_PLUGIN_DIR)
CFG_opencv := opencv: OPENCV=$(OPENCV) | $(CXX) | $(OPENCV_CFLAGS) | $(OPENCV_LIBS)
CFG_lenscv := lenscv: LENS_CV=$(LENS_CV) | $(HOST_CXX) | $(LENS_CV_CFLAGS) | $(LENS_CV_LIBS)
CFG_install := install: PREFIX=$(PREFIX) VERSION=$(VERSION)
CFG_dense := dense: $(DENSE_CFLAGS)
CFG_PARTS := cc arch cmocka link png v4l2 opencv lenscv install dense
STALE_png := $(BUILD)/fuzz-replay/fuzz_png $(BUILD)/fuzz-replay/fuzz_png.o $(BUILD)/fuzz-replay/fuzz_png-main.o
STALE_v4l2 := $(BUILD)/src/io/v4l2.o $(BUILD)/bin/fxd-cam $(BUILD)/tools/fxd-cam.o \
              $(BUILD)/tests/test_cam $(BUILD)/tests/test_cam.o $(BUILD)/tests/v4l2fake/*.so
STALE_opencv := $(BUILD)/tools/bench_opencv.o
STALE_lenscv := $(BUILD)/tests/opencv_ref
OFF_png := $(filter-out 1,$(PNG))
OFF_v4l2 := $(filter-out 1,$(V4L2))
OFF_opencv := $(filter-out 1,$(OPENCV))
OFF_lenscv := $(filter-out 1,$(LENS_CV))
$(foreach p,$(CFG_PARTS),$(call fxd_stamp,$(CFG)/$(p).stamp,CFG_$(p),$(if $(OFF_$(p)),$(STALE_$(p)))))

# ---- the build ----------------------------------------------------------------
.PHONY: all lib tools tests config check check-run check-deps demo install uninstall clean bench \
        bench-gst
.DEFAULT_GOAL := all
all: lib tools tests

lib: $(STATIC_LIB) $(SHARED_LIB)
tools: $(TOOLS)
tests: $(TEST_BINS) $(DENSE_TEST) $(V4L2_FAKE) $(OPENCV_REF)

# Prints the configuration this build was last planned with.
config:
	@cat $(CFG_PARTS:%=$(CFG)/%.stamp)

# Compiling. FILE_CFLAGS: an object's own flags (target-specific, below).
$(BUILD)/src/core/%.o: src/core/%.c
	@mkdir -p $(dir $@)
	@$(call msg,CC,$@)
	$(Q)$(CC) $(ALL_CFLAGS) $(CORE_WARN) $(FILE_CFLAGS) $(DEPFLAGS) -c $< -o $@

$(BUILD)/%.o: %.c
	@mkdir -p $(dir $@)
	@$(call msg,CC,$@)
	$(Q)$(CC) $(ALL_CFLAGS) $(FILE_CFLAGS) $(DEPFLAGS) -c $< -o $@

$(LIB_OBJ) $(TOOL_OBJ) $(TOOL_COMMON_OBJ) $(MAP_OBJ) $(TEST_OBJ) $(TEST_COMMON_OBJ): $(CFG)/cc.stamp
$(BUILD)/src/core/remap_avx2.o: private FILE_CFLAGS = $(AVX2_CFLAGS)
$(BUILD)/src/core/remap_avx2.o: $(CFG)/arch.stamp
$(BUILD)/src/io/png.o: private FILE_CFLAGS = $(PNG_CFLAGS)
$(BUILD)/src/io/png.o: $(CFG)/png.stamp
$(BUILD)/src/io/v4l2.o: private FILE_CFLAGS = $(V4L2_CFLAGS)
$(BUILD)/src/io/v4l2.o: $(CFG)/v4l2.stamp
$(BUILD)/tools/fxd-bench.o: private FILE_CFLAGS = $(if $(BENCH_CV_OBJ),-DFXD_HAVE_OPENCV=1)
$(BUILD)/tools/fxd-bench.o: $(CFG)/opencv.stamp
# The suites; test_cam and test_badinput learn where libv4l2 loads plugins.
CAM_TEST_OBJ := $(filter $(BUILD)/tests/test_cam.o $(BUILD)/tests/test_badinput.o,$(TEST_OBJ))
$(filter-out $(CAM_TEST_OBJ),$(TEST_OBJ)) $(TEST_COMMON_OBJ): private FILE_CFLAGS = $(CMOCKA_CFLAGS)
$(CAM_TEST_OBJ): private FILE_CFLAGS = $(CMOCKA_CFLAGS) \
  $(if $(V4L2_PLUGIN_DIR),-DFXD_V4L2_PLUGIN_DIR='"$(V4L2_PLUGIN_DIR)"')
$(CAM_TEST_OBJ): $(CFG)/v4l2.stamp
$(TEST_OBJ) $(TEST_COMMON_OBJ): $(CFG)/cmocka.stamp

# Linking. Every program: its objects, then the static library; LINK and
# EXTRA_LIBS are set per program below.
LINK = $(CC)
LINK_STAMPS := $(CFG)/link.stamp $(CFG)/png.stamp

# The archive's members depend on the configuration (v4l2.o).
$(STATIC_LIB): $(LIB_OBJ) $(CFG)/v4l2.stamp
	@mkdir -p $(dir $@)
	@$(call msg,AR,$@)
	$(Q)rm -f $@.tmp && $(AR) rcs $@.tmp $(LIB_OBJ) && mv -f $@.tmp $@

$(SHARED_LIB): $(LIB_OBJ) $(LINK_STAMPS) $(CFG)/v4l2.stamp
	@mkdir -p $(dir $@)
	@$(call msg,LD,$@)
	$(Q)$(CC) $(SAN) $(LDFLAGS) -shared -Wl,-soname,$(SONAME) -o $@ $(LIB_OBJ) $(LIBS) $(V4L2_LIBS)
	$(Q)ln -sf libfxdewarp.so.$(VERSION) $(BUILD)/lib/$(SONAME)
	$(Q)ln -sf $(SONAME) $(BUILD)/lib/libfxdewarp.so

$(TOOLS): $(BUILD)/bin/%: $(BUILD)/tools/%.o $(TOOL_COMMON_OBJ) $(STATIC_LIB) $(LINK_STAMPS)
	@mkdir -p $(dir $@)
	@$(call msg,LD,$@)
	$(Q)$(LINK) $(ARCH_CFLAGS) $(SAN) $(LDFLAGS) -o $@ $(filter %.o,$^) $(STATIC_LIB) $(LIBS) $(EXTRA_LIBS) -lpthread

$(TEST_BINS): $(BUILD)/tests/%: $(BUILD)/tests/%.o $(TEST_COMMON_OBJ) $(STATIC_LIB) $(LINK_STAMPS) $(CFG)/cmocka.stamp
	@mkdir -p $(dir $@)
	@$(call msg,LD,$@)
	$(Q)$(CC) $(ARCH_CFLAGS) $(SAN) $(LDFLAGS) -o $@ $(filter %.o,$^) $(STATIC_LIB) $(CMOCKA_LIBS) $(LIBS) -lpthread

$(BUILD)/bin/fxd-map: $(MAP_OBJ)

# The dense-only core and its suite (tests/dense/test_dense.c).
$(DENSE_OBJ): $(DENSE_DIR)/%.o: %.c $(CFG)/cc.stamp $(CFG)/dense.stamp
	@mkdir -p $(dir $@)
	@$(call msg,CC,$@)
	$(Q)$(CC) $(ALL_CFLAGS) $(CORE_WARN) $(DENSE_CFLAGS) $(FILE_CFLAGS) $(DEPFLAGS) -c $< -o $@
$(DENSE_DIR)/src/core/remap_avx2.o: private FILE_CFLAGS = $(AVX2_CFLAGS)
$(DENSE_DIR)/src/core/remap_avx2.o: $(CFG)/arch.stamp
$(DENSE_LIB): $(DENSE_OBJ)
	@$(call msg,AR,$@)
	$(Q)rm -f $@.tmp && $(AR) rcs $@.tmp $(DENSE_OBJ) && mv -f $@.tmp $@
$(DENSE_TEST).o: tests/dense/test_dense.c $(CFG)/cc.stamp $(CFG)/cmocka.stamp $(CFG)/dense.stamp
	@mkdir -p $(dir $@)
	@$(call msg,CC,$@)
	$(Q)$(CC) $(ALL_CFLAGS) $(CMOCKA_CFLAGS) $(DENSE_CFLAGS) $(DEPFLAGS) -c $< -o $@
$(DENSE_TEST): $(DENSE_TEST).o $(DENSE_LIB) $(LINK_STAMPS) $(CFG)/cmocka.stamp
	@$(call msg,LD,$@)
	$(Q)$(CC) $(ARCH_CFLAGS) $(SAN) $(LDFLAGS) -o $@ $< $(DENSE_LIB) $(CMOCKA_LIBS) -lpthread

$(BUILD)/bin/fxd-cam: private EXTRA_LIBS = $(V4L2_LIBS)
$(BUILD)/bin/fxd-cam: $(CFG)/v4l2.stamp

# fxd-bench with OpenCV: tools/bench_opencv.cpp, linked with $(CXX).
$(BUILD)/bin/fxd-bench: $(CFG)/opencv.stamp $(BENCH_CV_OBJ)
ifeq ($(OPENCV),1)
CXX_WARN := -Wall -Wextra -Werror -Wshadow -Wpointer-arith -Wcast-align -Wundef
$(BUILD)/bin/fxd-bench: private LINK = $(CXX)
$(BUILD)/bin/fxd-bench: private EXTRA_LIBS = $(OPENCV_LIBS)
$(BENCH_CV_OBJ): tools/bench_opencv.cpp $(CFG)/cc.stamp $(CFG)/opencv.stamp
	@mkdir -p $(dir $@)
	@$(call msg,CXX,$@)
	$(Q)$(CXX) -std=c++11 -Iinclude -fPIC $(CXX_WARN) $(OPENCV_CFLAGS) $(ARCH_CFLAGS) $(SAN) $(CFLAGS) \
	  $(DEPFLAGS) -c $< -o $@
endif

# Host examples (examples/*.c but the firmware ones): linked as the tools
# are; the suites run them (test_plan runs slice_ring).
EXAMPLE_BINS := $(BUILD)/examples/slice_ring
EXAMPLE_OBJ := $(EXAMPLE_BINS:%=%.o)
tests: $(EXAMPLE_BINS)
$(EXAMPLE_OBJ): $(CFG)/cc.stamp
$(EXAMPLE_BINS): $(BUILD)/examples/%: $(BUILD)/examples/%.o $(STATIC_LIB) $(LINK_STAMPS)
	@mkdir -p $(dir $@)
	@$(call msg,LD,$@)
	$(Q)$(CC) $(ARCH_CFLAGS) $(SAN) $(LDFLAGS) -o $@ $< $(STATIC_LIB) $(LIBS) -lpthread

# The fake V4L2 devices of test_cam: libv4l2 plugins, each with the
# parsing and answers they share (fake_common.c). The plugin's own source
# goes last, so that its includes are what the one .d file records.
V4L2_FAKE_COMMON := tests/v4l2fake/fake_common.c
$(V4L2_FAKE): $(BUILD)/tests/v4l2fake/%.so: tests/v4l2fake/%.c $(V4L2_FAKE_COMMON) $(CFG)/cc.stamp \
              $(CFG)/v4l2.stamp
	@mkdir -p $(dir $@)
	@$(call msg,CC,$@)
	$(Q)$(CC) -std=c99 -D_GNU_SOURCE -fPIC -shared $(WARN) $(V4L2_CFLAGS) $(ARCH_CFLAGS) $(CFLAGS) \
	  $(LDFLAGS) $(DEPFLAGS) -o $@ $(V4L2_FAKE_COMMON) $<

# The OpenCV reference of test_lens_opencv (host compiler, host OpenCV).
$(OPENCV_REF): tests/opencv_ref.cpp $(CFG)/lenscv.stamp
	@mkdir -p $(dir $@)
	@$(call msg,CXX,$@)
	$(Q)$(HOST_CXX) -std=c++11 -O2 -Wall -Wextra -Werror $(LENS_CV_CFLAGS) -o $@ $< $(LENS_CV_LIBS)

# ---- Fuzzing (clang + libFuzzer; host only) ------------------------------
# Harnesses: tests/fuzz/fuzz_*.c (entry point LLVMFuzzerTestOneInput;
# docs/fuzzing.md lists them and what each checks); fuzz_png only where
# the I/O layer has libpng (PNG above).
# make fuzz FUZZ_SECONDS=N builds every harness with FUZZ_CC (clang,
# -fsanitize=fuzzer,address,undefined) into FUZZ_DIR and runs each for N
# seconds (default 60; 0 only builds) on FUZZ_DIR/corpus/NAME, seeded
# from tests/fuzz/seeds/NAME and tests/fuzz/regress/NAME, one at a time
# (tests/fuzz/run.sh): executions per harness and a table at the end. A
# crash fails it and leaves the input in FUZZ_DIR/NAME-crash-*. FUZZ_FLAGS
# passes more libFuzzer flags. fuzz-run is the older name (FUZZ_TIME=N).
# The library code is compiled once more for it (coverage-instrumented)
# into FUZZ_DIR/libfxdfuzz.a from FUZZ_LIB_SRC: a harness for another
# parser adds its sources there. Its configuration is FUZZ_DIR's own stamp.
# Every harness is also linked with $(CC) against the library and
# tests/fuzz/replay.c (a cmocka main) as $(BUILD)/fuzz-replay/NAME, one of
# the suites of make check: it replays the seeds and regress inputs.
FUZZ_CC ?= clang
FUZZ_TIME ?= 60
FUZZ_SECONDS ?= $(FUZZ_TIME)
FUZZ_DIR ?= build/fuzz
FUZZ_FLAGS ?=
FUZZ_HARNESS := $(sort $(wildcard tests/fuzz/fuzz_*.c))
ifneq ($(PNG),1)
FUZZ_HARNESS := $(filter-out tests/fuzz/fuzz_png.c,$(FUZZ_HARNESS))
endif
FUZZ_BINS := $(FUZZ_HARNESS:tests/fuzz/%.c=$(FUZZ_DIR)/%)
FUZZ_LIB_SRC := $(CORE_SRC) $(MODEL_SRC) src/io/text.c src/io/lensfile.c src/io/opencv_import.c \
                src/io/calib_csv.c src/io/calib_coeffs.c tools/common/ptz.c \
                src/io/pnm.c src/io/png.c src/io/host_image.c src/io/y4m.c src/io/file.c
FUZZ_LIB_OBJ := $(FUZZ_LIB_SRC:%.c=$(FUZZ_DIR)/obj/%.o)
FUZZ_CFLAGS := -std=c99 -D_POSIX_C_SOURCE=200809L -D_DEFAULT_SOURCE -Iinclude -Isrc -g -O1 \
               -fno-omit-frame-pointer -fsanitize=address,undefined -fno-sanitize-recover=undefined \
               $(PNG_CFLAGS)
FUZZ_X86 := $(if $(filter x86_64-% amd64-%,$(shell $(FUZZ_CC) -dumpmachine 2>/dev/null)),-mavx2)
# Only a make that builds or runs the harnesses plans (and stamps) them:
# every other make would call FUZZ_CC (clang) for nothing.
ifneq ($(filter fuzz fuzz-build fuzz-run $(FUZZ_DIR)/%,$(MAKECMDGOALS)),)
CFG_fuzz := fuzz: $(FUZZ_CC) $(shell $(FUZZ_CC) -dumpversion 2>/dev/null) | $(FUZZ_CFLAGS) | $(FUZZ_X86) | $(PNG_LIBS)
$(call fxd_stamp,$(FUZZ_DIR)/config/fuzz.stamp,CFG_fuzz)
endif
.PHONY: fuzz fuzz-build fuzz-run
fuzz: fuzz-build
	@FUZZ_SECONDS="$(FUZZ_SECONDS)" FUZZ_DIR="$(FUZZ_DIR)" FUZZ_FLAGS="$(FUZZ_FLAGS)" \
	  sh tests/fuzz/run.sh $(FUZZ_BINS)
fuzz-run: fuzz
fuzz-build: $(FUZZ_BINS)
$(FUZZ_DIR)/obj/src/core/remap_avx2.o: private FILE_CFLAGS = $(FUZZ_X86)
$(FUZZ_LIB_OBJ): $(FUZZ_DIR)/obj/%.o: %.c $(FUZZ_DIR)/config/fuzz.stamp
	@mkdir -p $(dir $@)
	@$(call msg,CC,$@)
	$(Q)$(FUZZ_CC) $(FUZZ_CFLAGS) -fsanitize=fuzzer-no-link $(FILE_CFLAGS) $(DEPFLAGS) -c $< -o $@
$(FUZZ_DIR)/libfxdfuzz.a: $(FUZZ_LIB_OBJ)
	@$(call msg,AR,$@)
	$(Q)rm -f $@ && ar rcs $@ $^
$(FUZZ_BINS): $(FUZZ_DIR)/fuzz_%: tests/fuzz/fuzz_%.c $(FUZZ_DIR)/libfxdfuzz.a $(FUZZ_DIR)/config/fuzz.stamp
	@$(call msg,CCLD,$@)
	$(Q)$(FUZZ_CC) $(FUZZ_CFLAGS) -fsanitize=fuzzer $(DEPFLAGS) $< $(FUZZ_DIR)/libfxdfuzz.a $(PNG_LIBS) -lm -o $@
# The replay suites (host and cross builds, SANITIZE=1 too).
FUZZ_REPLAY := $(FUZZ_HARNESS:tests/fuzz/%.c=$(BUILD)/fuzz-replay/%)
TESTS := $(TEST_BINS) $(DENSE_TEST) $(FUZZ_REPLAY)
tests: $(FUZZ_REPLAY)
$(FUZZ_REPLAY:%=%.o): $(BUILD)/fuzz-replay/%.o: tests/fuzz/%.c $(CFG)/cc.stamp
	@mkdir -p $(dir $@)
	@$(call msg,CC,$@)
	$(Q)$(CC) $(ALL_CFLAGS) $(DEPFLAGS) -c $< -o $@
$(FUZZ_REPLAY:%=%-main.o): $(BUILD)/fuzz-replay/%-main.o: tests/fuzz/replay.c $(CFG)/cc.stamp $(CFG)/cmocka.stamp
	@mkdir -p $(dir $@)
	@$(call msg,CC,$@)
	$(Q)$(CC) $(ALL_CFLAGS) $(CMOCKA_CFLAGS) -DFXD_FUZZ_NAME='"$*"' $(DEPFLAGS) -c $< -o $@
$(FUZZ_REPLAY): $(BUILD)/fuzz-replay/%: $(BUILD)/fuzz-replay/%.o $(BUILD)/fuzz-replay/%-main.o \
                $(TOOL_COMMON_OBJ) $(STATIC_LIB) $(LINK_STAMPS) $(CFG)/cmocka.stamp
	@$(call msg,LD,$@)
	$(Q)$(CC) $(ARCH_CFLAGS) $(SAN) $(LDFLAGS) -o $@ $(filter %.o,$^) $(STATIC_LIB) \
	  $(CMOCKA_LIBS) $(LIBS) -lpthread
# ---- end of fuzzing ---------------------------------------------------------

# ---- make check -------------------------------------------------------------
# check-deps installs what the suites need when missing (as root), or prints
# the command to run (scripts/ensure-deps.sh). check-run is a separate make so
# that what check-deps installed (libv4l-dev, say) is seen when the build is
# planned: its stamps then rebuild what the new package changes.
# The suites find the tools through FXD_BIN. scripts/run-tests.sh lists every
# skipped test at the end; with STRICT=1 a skip that tests/skips-allowed.txt
# does not allow fails the run, and so does an optional part a suite needs
# being off (PNG, V4L2, the OpenCV reference; on the host also OpenCV itself,
# for fxd-bench's comparison).
STRICT_NEED := PNG V4L2 LENS_CV $(if $(CROSS_COMPILE),,OPENCV)
STRICT_OFF := $(foreach v,$(STRICT_NEED),$(if $(filter 1,$($(v))),,$(v)))
check-deps:
	@CC="$(CC)" CROSS_COMPILE="$(CROSS_COMPILE)" sh scripts/ensure-deps.sh cmocka

check: check-deps
	@$(MAKE) --no-print-directory check-run

check-run: all
	@if [ "$(STRICT)" = 1 ] && [ -n "$(strip $(STRICT_OFF))" ]; then \
	  echo "check: STRICT=1, but these optional parts are off: $(strip $(STRICT_OFF)) (make config shows why)" >&2; \
	  exit 1; fi
	@echo "== the core's files call each other one way only (scripts/core-calls.py)"
	@python3 scripts/core-calls.py $(CROSS_COMPILE)nm $(CORE_SRC:%.c=$(BUILD)/%.o)
	@FXD_BIN=$(BUILD)/bin FXD_RUNNER="$(RUNNER)" RUNNER="$(RUNNER)" FXD_STRICT="$(STRICT)" \
	  FXD_HOST_CC="$(CC) $(ARCH_CFLAGS)" sh scripts/run-tests.sh $(TESTS)

# ---- valgrind and soak (host only) -------------------------------------------
# make check-valgrind: the normal build (not SANITIZE: memcheck and ASan
# exclude each other), then valgrind memcheck ($(VALGRIND)) over
#  - the end-to-end suites VALGRIND_E2E, run natively with every tool they
#    start wrapped in $(VALGRIND) (FXD_TOOL_WRAPPER, tests/common/run.h).
#    For test_cam that is inside its unshare -m / mount --bind, so fxd-cam
#    and the fake libv4l2 plugin it loads are checked as well;
#  - every other suite, itself under $(VALGRIND), except VALGRIND_SKIP: the
#    long numeric suites (many minutes under memcheck; fxd-calib and
#    fxd-map detect run their code in the end-to-end suites) and
#    test_killsafe (it SIGKILLs its tools on purpose).
# Each process logs to $(BUILD)/valgrind/PID.log; a non-empty log (a
# memcheck error, a definite or indirect leak) fails the target and is
# printed, even where a test only checks that a tool failed.
# make soak: scripts/soak.sh, 100000 frames through fxd-apply's Y4M stream
# path with its memory use sampled (SOAK_FRAMES=N to change; not a test).
VALGRIND ?= valgrind --error-exitcode=99 --leak-check=full --errors-for-leak-kinds=definite,indirect --track-fds=no -q
VALGRIND_E2E := test_tools test_calib_tool test_cam test_badinput
VALGRIND_SKIP := test_calib test_circle test_lens_opencv test_killsafe
SOAK_FRAMES ?= 100000
.PHONY: check-valgrind check-valgrind-run soak
ifeq ($(CROSS_COMPILE),)
check-valgrind: check-deps
	@CC="$(CC)" sh scripts/ensure-deps.sh valgrind
	@$(MAKE) --no-print-directory check-valgrind-run

check-valgrind-run: all
	@vgdir=$(abspath $(BUILD))/valgrind; rm -rf "$$vgdir"; mkdir -p "$$vgdir"; \
	vg="$(VALGRIND) --log-file=$$vgdir/%p.log"; pass=0; fail=0; failed=""; \
	for t in $(TESTS); do n=$${t##*/}; \
	  case " $(VALGRIND_SKIP) " in *" $$n "*) echo "== $$t: not under valgrind"; continue ;; esac; \
	  case " $(VALGRIND_E2E) " in \
	    *" $$n "*) echo "== $$t (tools under valgrind)"; \
	      FXD_BIN=$(BUILD)/bin FXD_TOOL_WRAPPER="$$vg" $$t ;; \
	    *) echo "== $$t (under valgrind)"; FXD_BIN=$(BUILD)/bin $$vg $$t ;; \
	  esac && pass=$$((pass + 1)) || { fail=$$((fail + 1)); failed="$$failed $$n"; }; \
	done; \
	for f in "$$vgdir"/*.log; do \
	  if [ -s "$$f" ]; then echo "== valgrind report $$f:"; cat "$$f"; \
	    fail=$$((fail + 1)); failed="$$failed $${f##*/}"; fi; \
	done; \
	echo "valgrind: $$pass suites passed, $$fail failed (suites or reports)$${failed:+:$$failed}"; \
	[ "$$fail" = 0 ]

soak: $(BUILD)/bin/fxd-map $(BUILD)/bin/fxd-apply
	@FXD_BIN=$(BUILD)/bin SOAK_FRAMES=$(SOAK_FRAMES) sh scripts/soak.sh
else
check-valgrind soak:
	@echo "make $@ runs on the host (valgrind and /proc of the tool's own process)" >&2; exit 1
endif

demo: tools
	@FXD_BIN=$(BUILD)/bin RUNNER="$(RUNNER)" sh scripts/demo.sh out/demo

bench: tools
	@FXD_BIN=$(BUILD)/bin RUNNER="$(RUNNER)" sh scripts/bench.sh

# GStreamer's OpenCV dewarp element against fxdewarp on the 360-degree
# panorama, one CPU (host only; docs/bench.md).
bench-gst: tools
	@FXD_BIN=$(BUILD)/bin sh scripts/bench-gst-dewarp.sh

# ---- golden vectors (docs/golden.md) ---------------------------------------
# `make golden` regenerates maps/golden/ (maps, scene, digests.txt, README.md)
# with the host tools. Only when the format or the arithmetic changes on
# purpose; `make check` just reads the committed files (tests/test_golden.c).
# Host only: maps are never made by target tools (libm differs).
.PHONY: golden
ifeq ($(CROSS_COMPILE),)
golden: $(BUILD)/bin/fxd-map $(BUILD)/bin/fxd-apply $(BUILD)/tests/test_golden
	@FXD_BIN=$(BUILD)/bin FXD_TEST_GOLDEN=$(BUILD)/tests/test_golden \
	  sh scripts/make-golden.sh
else
golden:
	@echo "make golden runs on the host: maps are never generated by target tools" >&2; exit 1
endif
# ---- end of golden vectors -------------------------------------------------

# fxdewarp.pc: Libs.private names the optional libraries built in.
$(PCFILE): $(CFG)/install.stamp $(CFG)/png.stamp $(CFG)/v4l2.stamp
	@mkdir -p $(dir $@)
	@$(call msg,GEN,$@)
	$(Q)printf 'prefix=%s\nexec_prefix=$${prefix}\nlibdir=$${prefix}/lib\nincludedir=$${prefix}/include\n\nName: fxdewarp\nDescription: Fixed-point fisheye dewarp\nVersion: %s\nLibs: -L$${libdir} -lfxdewarp\nLibs.private: %s -lm\nCflags: -I$${includedir}\n' \
	  "$(PREFIX)" "$(VERSION)" "$(strip $(PNG_LIBS) $(V4L2_LIBS))" > $@

install: lib tools $(PCFILE)
	install -d $(DESTDIR)$(PREFIX)/include/fxdewarp $(DESTDIR)$(PREFIX)/lib/pkgconfig $(DESTDIR)$(PREFIX)/bin
	install -m 644 include/fxdewarp/*.h $(DESTDIR)$(PREFIX)/include/fxdewarp/
	install -m 644 $(STATIC_LIB) $(DESTDIR)$(PREFIX)/lib/
	install -m 755 $(SHARED_LIB) $(DESTDIR)$(PREFIX)/lib/
	ln -sf libfxdewarp.so.$(VERSION) $(DESTDIR)$(PREFIX)/lib/$(SONAME)
	ln -sf $(SONAME) $(DESTDIR)$(PREFIX)/lib/libfxdewarp.so
	install -m 644 $(PCFILE) $(DESTDIR)$(PREFIX)/lib/pkgconfig/fxdewarp.pc
	install -m 755 $(TOOLS) $(DESTDIR)$(PREFIX)/bin/

uninstall:
	rm -rf $(DESTDIR)$(PREFIX)/include/fxdewarp
	rm -f $(DESTDIR)$(PREFIX)/lib/libfxdewarp.* $(DESTDIR)$(PREFIX)/lib/pkgconfig/fxdewarp.pc
	rm -f $(TOOLS:$(BUILD)/bin/%=$(DESTDIR)$(PREFIX)/bin/%)

clean:
	rm -rf build out

# Header dependencies (-MMD -MP) of everything built so far.
-include $(wildcard $(BUILD)/*/*.d $(BUILD)/*/*/*.d $(BUILD)/*/*/*/*.d $(FUZZ_DIR)/*.d $(FUZZ_DIR)/obj/*/*/*.d)
include mk/firmware.mk
