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
# PNG=auto|1|0: libpng support in the I/O layer
PNG ?= auto
# -----------------------------------------------------------------------

ifeq ($(origin CC),default)
CC = $(CROSS_COMPILE)gcc
endif
ifeq ($(origin AR),default)
AR = $(CROSS_COMPILE)ar
endif

MACHINE := $(shell $(CC) -dumpmachine 2>/dev/null || echo unknown)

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

VERSION := 0.1.0
SOMAJOR := 0

# Flags the build needs (not meant to be changed)
WARN := -Wall -Wextra -Werror -Wshadow -Wstrict-prototypes -Wmissing-prototypes \
        -Wpointer-arith -Wcast-align -Wwrite-strings -Wundef -Wvla
CORE_WARN := -Wconversion -Wsign-conversion
BASE_CFLAGS := -std=c99 -D_POSIX_C_SOURCE=200809L -D_DEFAULT_SOURCE -D_FILE_OFFSET_BITS=64 -Iinclude -Isrc -fPIC $(WARN)
ifeq ($(SANITIZE),1)
SAN := -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all
endif

ifeq ($(PNG),auto)
PNG := $(shell $(PKG_CONFIG) --exists libpng 2>/dev/null && echo 1 || echo 0)
endif
ifeq ($(PNG),1)
PNG_CFLAGS := -DFXD_HAVE_PNG=1 $(shell $(PKG_CONFIG) --cflags libpng)
PNG_LIBS := $(shell $(PKG_CONFIG) --libs libpng)
endif

CMOCKA_CFLAGS := $(shell $(PKG_CONFIG) --cflags cmocka 2>/dev/null)
CMOCKA_LIBS := $(shell $(PKG_CONFIG) --libs cmocka 2>/dev/null || echo -lcmocka)

CORE_SRC := $(sort $(wildcard src/core/*.c))
MODEL_SRC := $(sort $(wildcard src/model/*.c))
IO_SRC := $(sort $(wildcard src/io/*.c))
LIB_SRC := $(CORE_SRC) $(MODEL_SRC) $(IO_SRC)
LIB_OBJ := $(LIB_SRC:%.c=$(BUILD)/%.o)
TOOL_SRC := $(sort $(wildcard tools/fxd-*.c))
TOOLS := $(TOOL_SRC:tools/%.c=$(BUILD)/bin/%)
TOOL_COMMON := $(sort $(wildcard tools/common/*.c))
TOOL_COMMON_OBJ := $(TOOL_COMMON:%.c=$(BUILD)/%.o)
TEST_SRC := $(sort $(wildcard tests/test_*.c))
TESTS := $(TEST_SRC:tests/%.c=$(BUILD)/tests/%)
TEST_COMMON := $(sort $(wildcard tests/common/*.c))
TEST_COMMON_OBJ := $(TEST_COMMON:%.c=$(BUILD)/%.o)

STATIC_LIB := $(BUILD)/lib/libfxdewarp.a
SHARED_LIB := $(BUILD)/lib/libfxdewarp.so.$(VERSION)
SONAME := libfxdewarp.so.$(SOMAJOR)

ALL_CFLAGS = $(BASE_CFLAGS) $(ARCH_CFLAGS) $(SAN) $(CFLAGS)
LIBS := $(PNG_LIBS) -lm

# ---- V4L2 capture: fxd-cam (optional) ------------------------------------
# V4L2=auto|1|0. Where pkg-config finds libv4l2 for the target (Debian:
# libv4l-dev; for a cross build the target's multiarch package), the
# library gets src/io/v4l2.c (include/fxdewarp/v4l2.h), fxd-cam is built
# and linked with -lv4l2 (so is the shared library, and fxdewarp.pc lists
# it in Libs.private), and the tests get test_cam and its fake capture and
# output devices, libv4l2 plugins built as $(BUILD)/tests/v4l2fake/
# fake_capture.so and fake_output.so. Without libv4l2 all of that is
# simply left out of the build.
V4L2 ?= auto
ifeq ($(V4L2),auto)
V4L2 := $(shell $(PKG_CONFIG) --exists libv4l2 2>/dev/null && echo 1 || echo 0)
endif
ifeq ($(V4L2),1)
V4L2_CFLAGS := $(shell $(PKG_CONFIG) --cflags libv4l2)
V4L2_LIBS := $(shell $(PKG_CONFIG) --libs libv4l2)
V4L2_FAKE := $(BUILD)/tests/v4l2fake/fake_capture.so $(BUILD)/tests/v4l2fake/fake_output.so
V4L2_PC_LIBS := $(V4L2_LIBS)
$(BUILD)/src/io/v4l2.o: ALL_CFLAGS += $(V4L2_CFLAGS)
$(BUILD)/bin/fxd-cam $(SHARED_LIB): LIBS += $(V4L2_LIBS)
# libv4l2 loads plugins from its libdir's libv4l/plugins only (test_cam binds over it)
V4L2_PLUGIN_DIR := $(shell $(PKG_CONFIG) --variable=libdir libv4l2)/libv4l/plugins
$(BUILD)/tests/test_cam.o: ALL_CFLAGS += -DFXD_V4L2_PLUGIN_DIR='"$(V4L2_PLUGIN_DIR)"'
$(BUILD)/tests/test_badinput.o: ALL_CFLAGS += -DFXD_V4L2_PLUGIN_DIR='"$(V4L2_PLUGIN_DIR)"'
.DEFAULT_GOAL := all
tests: $(V4L2_FAKE)
$(BUILD)/tests/v4l2fake/%.so: tests/v4l2fake/%.c
	@mkdir -p $(dir $@)
	$(CC) -std=c99 -D_GNU_SOURCE -fPIC -shared $(WARN) $(V4L2_CFLAGS) $(ARCH_CFLAGS) $(CFLAGS) \
	  $(LDFLAGS) -o $@ $<
else
LIB_OBJ := $(filter-out $(BUILD)/src/io/v4l2.o,$(LIB_OBJ))
TOOLS := $(filter-out $(BUILD)/bin/fxd-cam,$(TOOLS))
TESTS := $(filter-out $(BUILD)/tests/test_cam,$(TESTS))
endif
# ---- end of V4L2 capture -------------------------------------------------

.PHONY: all lib tools tests check check-run check-deps demo install uninstall clean bench
all: lib tools tests

lib: $(STATIC_LIB) $(SHARED_LIB)
tools: $(TOOLS)
tests: $(TESTS)

# Per-file flags of the SIMD kernels (src/core/remap_<arch>.c). Every file
# is compiled on every target and is empty unless it is for that target;
# only remap_avx2.c needs a flag beyond the target's baseline (x86-64 has
# SSE2, aarch64 and the armv7 ARCH_CFLAGS above have NEON). remap_c.c picks
# AVX2 at run time (CPUID), so nothing else may be built with -mavx2.
# With GCC remap_avx2.c is also scheduled before register allocation,
# pressure-aware (-fschedule-insns -fsched-pressure, when $(CC) takes them):
# on case A (fxd_remap_plane_u8 alone, Zen 1) the gray8 mesh F = 8 went from
# 2.58 to 2.47 ms and its NV12 chroma plane from 1.25 to 1.17 ms, the dense
# maps within 3% either way.
ARCH_FILE_CFLAGS :=
AVX2_SCHED_CFLAGS := $(shell $(CC) -Werror -fschedule-insns -fsched-pressure -x c -c /dev/null \
                       -o /dev/null 2>/dev/null && echo -fschedule-insns -fsched-pressure)
ifneq ($(filter x86_64-% amd64-%,$(MACHINE)),)
$(BUILD)/src/core/remap_avx2.o: ARCH_FILE_CFLAGS := -mavx2 $(AVX2_SCHED_CFLAGS)
endif

$(BUILD)/src/core/%.o: src/core/%.c $(wildcard include/fxdewarp/*.h src/core/*.h)
	@mkdir -p $(dir $@)
	$(CC) $(ALL_CFLAGS) $(CORE_WARN) $(ARCH_FILE_CFLAGS) -c $< -o $@

$(BUILD)/src/io/%.o: src/io/%.c $(wildcard include/fxdewarp/*.h src/io/*.h)
	@mkdir -p $(dir $@)
	$(CC) $(ALL_CFLAGS) $(PNG_CFLAGS) -c $< -o $@

$(BUILD)/%.o: %.c $(wildcard include/fxdewarp/*.h src/*/*.h tools/common/*.h tests/common/*.h)
	@mkdir -p $(dir $@)
	$(CC) $(ALL_CFLAGS) $(CMOCKA_CFLAGS) -c $< -o $@

$(STATIC_LIB): $(LIB_OBJ)
	@mkdir -p $(dir $@)
	rm -f $@.tmp
	$(AR) rcs $@.tmp $^
	mv -f $@.tmp $@

$(SHARED_LIB): $(LIB_OBJ)
	@mkdir -p $(dir $@)
	$(CC) $(SAN) $(LDFLAGS) -shared -Wl,-soname,$(SONAME) -o $@ $^ $(LIBS)
	ln -sf libfxdewarp.so.$(VERSION) $(BUILD)/lib/$(SONAME)
	ln -sf $(SONAME) $(BUILD)/lib/libfxdewarp.so

$(BUILD)/bin/%: $(BUILD)/tools/%.o $(TOOL_COMMON_OBJ) $(STATIC_LIB)
	@mkdir -p $(dir $@)
	$(CC) $(ARCH_CFLAGS) $(SAN) $(LDFLAGS) -o $@ $< $(TOOL_COMMON_OBJ) $(STATIC_LIB) $(LIBS) -lpthread

$(BUILD)/tests/%: $(BUILD)/tests/%.o $(TEST_COMMON_OBJ) $(STATIC_LIB)
	@mkdir -p $(dir $@)
	$(CC) $(ARCH_CFLAGS) $(SAN) $(LDFLAGS) -o $@ $< $(TEST_COMMON_OBJ) $(STATIC_LIB) $(CMOCKA_LIBS) $(LIBS) -lpthread

# ---- OpenCV (optional, benchmark only) ----------------------------------
# OPENCV=auto|1|0. With OpenCV's C++ library (Debian: libopencv-dev, found
# with pkg-config opencv4 for the target), fxd-bench also times cv::remap:
# tools/bench_opencv.cpp is compiled with $(CXX), fxd-bench.o gets
# -DFXD_HAVE_OPENCV=1, and fxd-bench alone is linked with $(CXX) against
# opencv_imgproc and opencv_core. Nothing else sees OpenCV; without it
# fxd-bench builds through the generic tool rule above.
OPENCV ?= auto
ifeq ($(origin CXX),default)
CXX = $(CROSS_COMPILE)g++
endif
ifeq ($(OPENCV),auto)
OPENCV := $(shell $(PKG_CONFIG) --exists opencv4 2>/dev/null && command -v $(CXX) >/dev/null 2>&1 && echo 1 || echo 0)
endif
ifeq ($(OPENCV),1)
OPENCV_CFLAGS := $(patsubst -I%,-isystem %,$(shell $(PKG_CONFIG) --cflags opencv4))
OPENCV_LIBS := $(filter-out -lopencv_%,$(shell $(PKG_CONFIG) --libs opencv4)) -lopencv_imgproc -lopencv_core
CXX_WARN := -Wall -Wextra -Werror -Wshadow -Wpointer-arith -Wcast-align -Wundef
BENCH_CV_OBJ := $(BUILD)/tools/bench_opencv.o
$(BUILD)/tools/fxd-bench.o: ALL_CFLAGS += -DFXD_HAVE_OPENCV=1
$(BUILD)/tools/fxd-bench.o: tools/bench_opencv.h
$(BENCH_CV_OBJ): tools/bench_opencv.cpp tools/bench_opencv.h $(wildcard include/fxdewarp/*.h)
	@mkdir -p $(dir $@)
	$(CXX) -std=c++11 -Iinclude -fPIC $(CXX_WARN) $(OPENCV_CFLAGS) $(ARCH_CFLAGS) $(SAN) $(CFLAGS) -c $< -o $@
$(BUILD)/bin/fxd-bench: $(BUILD)/tools/fxd-bench.o $(BENCH_CV_OBJ) $(TOOL_COMMON_OBJ) $(STATIC_LIB)
	@mkdir -p $(dir $@)
	$(CXX) $(ARCH_CFLAGS) $(SAN) $(LDFLAGS) -o $@ $< $(BENCH_CV_OBJ) $(TOOL_COMMON_OBJ) $(STATIC_LIB) $(OPENCV_LIBS) $(LIBS) -lpthread
endif
# ---- end of OpenCV -------------------------------------------------------

# ---- OpenCV reference for the lens models (tests only) -------------------
# tests/opencv_ref.cpp prints cv::initUndistortRectifyMap and
# cv::fisheye::initUndistortRectifyMap / distortPoints values; the suite
# test_lens_opencv compares the lens models with them, and says that it
# skips where the program is not built. Built where pkg-config finds
# opencv4 for the target (not with OPENCV=0); never linked into anything.
ifneq ($(OPENCV),0)
LENS_CV := $(shell $(PKG_CONFIG) --exists opencv4 2>/dev/null && command -v $(CXX) >/dev/null 2>&1 && echo 1 || echo 0)
endif
ifeq ($(LENS_CV),1)
OPENCV_REF := $(BUILD)/tests/opencv_ref
tests: $(OPENCV_REF)
$(OPENCV_REF): tests/opencv_ref.cpp
	@mkdir -p $(dir $@)
	$(CXX) -std=c++11 -O2 -Wall -Wextra -Werror $(patsubst -I%,-isystem %,$(shell $(PKG_CONFIG) --cflags opencv4)) \
	  $(ARCH_CFLAGS) $(LDFLAGS) -o $@ $< $(filter-out -lopencv_%,$(shell $(PKG_CONFIG) --libs opencv4)) \
	  -lopencv_calib3d -lopencv_imgproc -lopencv_core
endif
# ---- end of OpenCV reference ----------------------------------------------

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
# parser adds its sources there.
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
.PHONY: fuzz fuzz-build fuzz-run
fuzz: fuzz-build
	@FUZZ_SECONDS="$(FUZZ_SECONDS)" FUZZ_DIR="$(FUZZ_DIR)" FUZZ_FLAGS="$(FUZZ_FLAGS)" \
	  sh tests/fuzz/run.sh $(FUZZ_BINS)
fuzz-run: fuzz
fuzz-build: $(FUZZ_BINS)
$(FUZZ_DIR)/obj/src/core/remap_avx2.o: FUZZ_FILE_CFLAGS = $(if $(filter x86_64-% amd64-%,$(shell $(FUZZ_CC) -dumpmachine 2>/dev/null)),-mavx2)
$(FUZZ_DIR)/obj/%.o: %.c $(wildcard include/fxdewarp/*.h src/*/*.h)
	@mkdir -p $(dir $@)
	$(FUZZ_CC) $(FUZZ_CFLAGS) -fsanitize=fuzzer-no-link $(FUZZ_FILE_CFLAGS) -c $< -o $@
$(FUZZ_DIR)/libfxdfuzz.a: $(FUZZ_LIB_OBJ)
	rm -f $@
	ar rcs $@ $^
$(FUZZ_DIR)/fuzz_%: tests/fuzz/fuzz_%.c tests/fuzz/fuzz_mapfix.h $(FUZZ_DIR)/libfxdfuzz.a
	$(FUZZ_CC) $(FUZZ_CFLAGS) -fsanitize=fuzzer $< $(FUZZ_DIR)/libfxdfuzz.a $(PNG_LIBS) -lm -o $@
# The replay suites (host and cross builds, SANITIZE=1 too).
FUZZ_REPLAY := $(FUZZ_HARNESS:tests/fuzz/%.c=$(BUILD)/fuzz-replay/%)
TESTS += $(FUZZ_REPLAY)
tests: $(FUZZ_REPLAY)
$(FUZZ_REPLAY:%=%.o): $(BUILD)/fuzz-replay/%.o: tests/fuzz/%.c tests/fuzz/fuzz_mapfix.h \
                      $(wildcard include/fxdewarp/*.h tools/common/*.h)
	@mkdir -p $(dir $@)
	$(CC) $(ALL_CFLAGS) $(PNG_CFLAGS) -c $< -o $@
$(FUZZ_REPLAY:%=%-main.o): $(BUILD)/fuzz-replay/%-main.o: tests/fuzz/replay.c
	@mkdir -p $(dir $@)
	$(CC) $(ALL_CFLAGS) $(CMOCKA_CFLAGS) -DFXD_FUZZ_NAME='"$*"' -c $< -o $@
$(FUZZ_REPLAY): $(BUILD)/fuzz-replay/%: $(BUILD)/fuzz-replay/%.o $(BUILD)/fuzz-replay/%-main.o \
                $(TOOL_COMMON_OBJ) $(STATIC_LIB)
	$(CC) $(ARCH_CFLAGS) $(SAN) $(LDFLAGS) -o $@ $< $@-main.o $(TOOL_COMMON_OBJ) $(STATIC_LIB) \
	  $(CMOCKA_LIBS) $(LIBS) -lpthread
# ---- end of fuzzing ---------------------------------------------------------

# Installs cmocka when missing (as root), or prints the command to run.
check-deps:
	@CC="$(CC)" CROSS_COMPILE="$(CROSS_COMPILE)" sh scripts/ensure-deps.sh cmocka

# Runs every cmocka suite; tests that run tools find them through FXD_BIN.
# check-run is a separate make so that what check-deps installed (a cross
# compiler, say) is seen when the build is planned.
check: check-deps
	@$(MAKE) --no-print-directory check-run

check-run: all
	@FXD_BIN=$(BUILD)/bin FXD_RUNNER="$(RUNNER)" RUNNER="$(RUNNER)" \
	  sh scripts/run-tests.sh $(TESTS)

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

PCFILE := $(BUILD)/fxdewarp.pc
$(PCFILE): FORCE
	@mkdir -p $(dir $@)
	printf 'prefix=%s\nexec_prefix=$${prefix}\nlibdir=$${prefix}/lib\nincludedir=$${prefix}/include\n\nName: fxdewarp\nDescription: Fixed-point fisheye dewarp\nVersion: %s\nLibs: -L$${libdir} -lfxdewarp\nLibs.private: %s -lm\nCflags: -I$${includedir}\n' \
	  "$(PREFIX)" "$(VERSION)" "$(strip $(PNG_LIBS) $(V4L2_PC_LIBS))" > $@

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

# FORCE is phony: under the bare .SECONDARY below, a missing plain FORCE
# file would not make fxdewarp.pc be written again (PREFIX, libraries).
.PHONY: FORCE
FORCE:
.SECONDARY:
include mk/firmware.mk
