/*
 * tools/common/kernel.h - `--kernel NAME` and FXD_KERNEL: which kernels a
 * tool's remaps run, so a user can compare kernels without writing C.
 */
#ifndef FXD_TOOL_KERNEL_H
#define FXD_TOOL_KERNEL_H

#include "fxdewarp/remap.h"

/** The --kernel line every tool's --help shows. */
#define TOOL_KERNEL_HELP                                                               \
    "  --kernel K          row kernels: auto (default: the fastest this build and CPU\n"  \
    "                      offer), scalar, sse2, avx2 or neon; also FXD_KERNEL=K in the\n" \
    "                      environment (the flag wins). The bytes are the same; only\n"  \
    "                      the speed differs\n"

/**
 * Select the kernels of every later remap of the process (fxd_remap_set_kernel):
 * `name` from --kernel, or NULL for $FXD_KERNEL, or neither for auto. Call it
 * before starting threads. Returns TOOL_EXIT_OK, or TOOL_EXIT_USAGE after
 * saying why (an unknown name, or a kernel this build or CPU lacks, with the
 * ones it has).
 */
int tool_kernel_select(const char *name);

#endif /* FXD_TOOL_KERNEL_H */
