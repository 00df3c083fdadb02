# mk/firmware.mk - firmware fitness of the integer core: `make firmware`.
#
# Included at the end of the Makefile (include mk/firmware.mk: after BUILD,
# STATIC_LIB, WARN and CORE_WARN are set), or given beside it:
#   make -f Makefile -f mk/firmware.mk firmware
# `make firmware` needs nothing from the Makefile; `make example-map` does.
#
# For each target of FW_TARGETS, builds the scalar files of src/core alone
# (every src/core/*.c except the SIMD kernels *_neon.c, *_sse2.c, *_avx2.c)
# freestanding and soft-float, into build/firmware/<target>/, and runs
# scripts/firmware-check.py on the objects: first on what a camera links
# (FW_SRC: all of them but the host-only FW_HOST_SRC, the map writer,
# which alone is held to the size budget), then on all of them with the
# host-only files (the "<target>-writer" check: the same allow-list, sizes
# reported, no budget). That fails unless every symbol
# the objects leave undefined is on the allow-list (memcpy memset memmove:
# the proof that the core is integer-only, as a float operation would need
# a helper such as __aeabi_i2f), and prints .text/.data/.bss and the worst
# stack depth of each public function from the -fcallgraph-info graphs.
# For the Cortex-M4 it also links examples/flash_frame.c with the core and
# checks that the link pulled nothing from libc or libgcc but the
# allow-list. docs/firmware.md explains the output.
#
#   make firmware                         every target below
#   make firmware FW_TARGETS=cortex-m4    one of them (also: make firmware-cortex-m4)
#   make example-map                      regenerate examples/example_map.c (host build)
#
# ---- change these -----------------------------------------------------
FW_TARGETS ?= cortex-m4 cortex-m4-dense cortex-a7 aarch64
FW_CROSS_cortex-m4 ?= arm-none-eabi-
FW_CROSS_cortex-m4-dense ?= $(FW_CROSS_cortex-m4)
FW_CROSS_cortex-a7 ?= arm-none-eabi-
FW_CROSS_aarch64 ?= aarch64-linux-gnu-
FW_OPT ?= -Os
FW_PYTHON ?= python3
# Undefined symbols the core may leave for the firmware's libc.
FW_ALLOW ?= memcpy memset memmove
# Size budget of the whole scalar core, bytes of .text (code + rodata).
FW_TEXT_MAX_cortex-m4 ?= 12288
# The dense-only core (config.h FXD_DENSE_ONLY: no mesh maps, tile plans,
# packed 4:2:2 or slice mode) on the same Cortex-M4.
FW_TEXT_MAX_cortex-m4-dense ?= 6144
# Optional stack budgets per target (bytes, worst public function).
FW_STACK_MAX_cortex-m4 ?=
# 1: recursion, indirect calls and dynamic stack frames fail the check
# (by default they are reported, and the figure marked a lower bound).
FW_STACK_STRICT ?= 0
# -----------------------------------------------------------------------

# A target that is not named in FW_TARGETS by default needs FW_CROSS_<t>
# and FW_ARCH_<t>, e.g. FW_TARGETS="cortex-m4 cortex-m0" FW_CROSS_cortex-m0=arm-none-eabi-
# FW_ARCH_cortex-m0="-mcpu=cortex-m0 -mthumb -mfloat-abi=soft".
FW_ARCH_cortex-m4 ?= -mcpu=cortex-m4 -mthumb -mfloat-abi=soft
FW_ARCH_cortex-m4-dense ?= $(FW_ARCH_cortex-m4) -DFXD_DENSE_ONLY=1
FW_ARCH_cortex-a7 ?= -mcpu=cortex-a7 -marm -mfloat-abi=soft
FW_ARCH_aarch64 ?= -mgeneral-regs-only

FW_SAVED_DEFAULT_GOAL := $(.DEFAULT_GOAL)
ifndef fxd_stamp
include mk/config.mk
endif

FW_DIR := build/firmware
FW_SIMD := %_neon.c %_sse2.c %_avx2.c
# Core files a camera never links: the map writer (maps are made on a
# host). Freestanding like the rest, checked beside it, outside the budget.
FW_HOST_SRC := src/core/mapwrite.c
FW_SRC := $(filter-out $(FW_SIMD) $(FW_HOST_SRC),$(sort $(wildcard src/core/*.c)))
# The flags the check needs (-fstack-usage, -fcallgraph-info) and the
# core's warnings; WARN and CORE_WARN come from the Makefile when included.
FW_CFLAGS = -std=c99 -ffreestanding $(FW_OPT) -Iinclude -Isrc \
            -Wall -Wextra -Werror -Wconversion $(WARN) $(CORE_WARN) \
            -fstack-usage -fcallgraph-info=su -ffunction-sections -fdata-sections -MMD -MP

FW_EXAMPLE_SRC := examples/flash_frame.c examples/example_map.c examples/startup_cortex_m4.c
FW_EXAMPLE_LD := examples/cortex-m4.ld
FW_EXAMPLE_ELF := $(FW_DIR)/cortex-m4/flash_frame.elf
FW_EXAMPLE_MAP := $(FW_DIR)/cortex-m4/flash_frame.map
FW_EXAMPLE_OBJ := $(FW_EXAMPLE_SRC:%.c=$(FW_DIR)/cortex-m4/%.o)
# Defined by cortex-m4.ld, referenced by the start-up code.
FW_LD_SYMBOLS := _sidata _sdata _edata _sbss _ebss _estack

# fw_target,T: the objects of target T and the rule that compiles them.
# Each target's compiler and flags are its configuration stamp
# (mk/config.mk): a changed FW_OPT or compiler rebuilds that target. Only a
# make that builds firmware stamps them (FW_GOALS), so no other make calls
# the cross compilers.
define fw_target
FW_OBJ_$(1) := $$(FW_SRC:%.c=$$(FW_DIR)/$(1)/%.o)
FW_HOST_OBJ_$(1) := $$(FW_HOST_SRC:%.c=$$(FW_DIR)/$(1)/%.o)
$$(FW_DIR)/$(1)/%.o: %.c $$(FW_DIR)/$(1)/config/fw.stamp
	@mkdir -p $$(dir $$@)
	@$$(call msg,CC,$$@)
	$$(Q)$$(FW_CROSS_$(1))gcc $$(FW_ARCH_$(1)) $$(FW_CFLAGS) -c $$< -o $$@
-include $$(wildcard $$(FW_DIR)/$(1)/src/core/*.d $$(FW_DIR)/$(1)/examples/*.d)
ifneq ($$(filter $$(FW_GOALS),$$(MAKECMDGOALS)),)
FW_CFG_$(1) = fw: $$(FW_CROSS_$(1))gcc $$(shell $$(FW_CROSS_$(1))gcc -dumpversion 2>/dev/null) | $$(FW_ARCH_$(1)) | $$(FW_CFLAGS)
$$(call fxd_stamp,$$(FW_DIR)/$(1)/config/fw.stamp,FW_CFG_$(1))
endif
endef
FW_GOALS := firmware $(FW_TARGETS:%=firmware-%) $(FW_DIR)/%
$(foreach t,$(FW_TARGETS),$(eval $(call fw_target,$(t))))

# fw_check,T: the check of target T's core objects (a shell command).
fw_check = $(FW_PYTHON) scripts/firmware-check.py --target $(1) --tools $(FW_CROSS_$(1)) \
  --desc "$(FW_CROSS_$(1))gcc $(strip $(FW_ARCH_$(1))) -ffreestanding $(FW_OPT)" \
  --allow "$(FW_ALLOW)" $(if $(FW_TEXT_MAX_$(1)),--max-text $(FW_TEXT_MAX_$(1))) \
  $(if $(FW_STACK_MAX_$(1)),--max-stack $(FW_STACK_MAX_$(1))) \
  $(if $(filter 1,$(FW_STACK_STRICT)),--strict-stack) \
  --report $(FW_DIR)/$(1)/report.txt $(FW_OBJ_$(1))

# fw_writer_check,T: the core with its host-only files (the map writer):
# freestanding on the same allow-list, no size budget (a camera does not
# link them), its report beside the camera core's.
fw_writer_check = $(FW_PYTHON) scripts/firmware-check.py --target $(1)-writer --tools $(FW_CROSS_$(1)) \
  --desc "core + $(FW_HOST_SRC), $(FW_CROSS_$(1))gcc $(strip $(FW_ARCH_$(1))) -ffreestanding $(FW_OPT)" \
  --allow "$(FW_ALLOW)" $(if $(filter 1,$(FW_STACK_STRICT)),--strict-stack) \
  --report $(FW_DIR)/$(1)/writer-report.txt $(FW_OBJ_$(1)) $(FW_HOST_OBJ_$(1))

# The example, linked for the Cortex-M4 with no libc but what it pulls in
# for the allow-list; the link map proves which archive members came.
fw_example_check = $(FW_PYTHON) scripts/firmware-check.py --target cortex-m4-example \
  --tools $(FW_CROSS_cortex-m4) --desc "core + $(FW_EXAMPLE_SRC), -nostdlib -T $(FW_EXAMPLE_LD) -lc -lgcc" \
  --allow "$(FW_ALLOW)" --defined "$(FW_LD_SYMBOLS)" --roots Reset_Handler,main \
  $(if $(filter 1,$(FW_STACK_STRICT)),--strict-stack) \
  --elf $(FW_EXAMPLE_ELF) --linkmap $(FW_EXAMPLE_MAP) \
  --report $(FW_DIR)/cortex-m4/example-report.txt $(FW_OBJ_cortex-m4) $(FW_EXAMPLE_OBJ)

FW_HAS_M4 := $(filter cortex-m4,$(FW_TARGETS))

$(FW_EXAMPLE_ELF): $(FW_OBJ_cortex-m4) $(FW_EXAMPLE_OBJ) $(FW_EXAMPLE_LD)
	@$(call msg,LD,$@)
	$(Q)$(FW_CROSS_cortex-m4)gcc $(FW_ARCH_cortex-m4) -nostdlib -T $(FW_EXAMPLE_LD) \
	  -Wl,--gc-sections -Wl,-Map=$(FW_EXAMPLE_MAP) -o $@ \
	  $(FW_OBJ_cortex-m4) $(FW_EXAMPLE_OBJ) -lc -lgcc

.PHONY: firmware example-map $(FW_TARGETS:%=firmware-%)

# Every target is checked (and printed) even when one fails; the result
# fails if any did.
firmware: $(foreach t,$(FW_TARGETS),$(FW_OBJ_$(t)) $(FW_HOST_OBJ_$(t))) $(if $(FW_HAS_M4),$(FW_EXAMPLE_ELF))
	@rc=0; \
	$(foreach t,$(FW_TARGETS),$(call fw_check,$(t)) || rc=1; echo; $(call fw_writer_check,$(t)) || rc=1; echo;) \
	$(if $(FW_HAS_M4),$(fw_example_check) || rc=1;) \
	exit $$rc

define fw_phony
firmware-$(1): $$(FW_OBJ_$(1)) $$(FW_HOST_OBJ_$(1)) $(if $(filter cortex-m4,$(1)),$$(FW_EXAMPLE_ELF))
	@rc=0; $$(call fw_check,$(1)) || rc=1; echo; $$(call fw_writer_check,$(1)) || rc=1; \
	$(if $(filter cortex-m4,$(1)),echo; $$(fw_example_check) || rc=1;) exit $$$$rc
endef
$(foreach t,$(FW_TARGETS),$(eval $(call fw_phony,$(t))))

# ---- The example's map ---------------------------------------------------
# examples/example_map.c is generated and committed: a map made by fxd-map
# gen, turned into C by fxd-map emit-c (fxd_map_emit_c). Host build only.
FW_EXAMPLE_MAP_ARGS := --src 64x48 --fov 180 --out 32x24 --hfov 90
# The first line of examples/example_map.c (kept as it was when map2c,
# the program fxd-map emit-c replaces, wrote the file).
FW_EXAMPLE_MAP_NOTE := Regenerate: make example-map (fxd-map gen -o example.fxdmap $(FW_EXAMPLE_MAP_ARGS); map2c fxd_example_map example.fxdmap examples/example_map.c)

ifeq ($(BUILD)$(STATIC_LIB),)
example-map:
	@echo "example-map needs the Makefile's host build: make -f Makefile -f mk/firmware.mk example-map" >&2; exit 1
else
example-map: $(BUILD)/bin/fxd-map
	@mkdir -p $(BUILD)/examples
	cd $(BUILD)/examples && $(RUNNER) ../bin/fxd-map gen -o example.fxdmap $(FW_EXAMPLE_MAP_ARGS)
	$(RUNNER) $(BUILD)/bin/fxd-map emit-c fxd_example_map $(BUILD)/examples/example.fxdmap \
	  -o examples/example_map.c --note "$(FW_EXAMPLE_MAP_NOTE)"
endif

.DEFAULT_GOAL := $(FW_SAVED_DEFAULT_GOAL)
