/*
 * tools/common/kernel.c - `--kernel NAME` and FXD_KERNEL (kernel.h).
 */
#include "kernel.h"

#include <stdlib.h>
#include <string.h>

#include "tool.h"
#include "fxdewarp/status.h"

static const struct {
    const char *name;
    fxd_kernel k;
} kernels[] = {
    {"auto", FXD_KERNEL_AUTO},
    {"scalar", FXD_KERNEL_SCALAR},
    {"sse2", FXD_KERNEL_SSE2},
    {"avx2", FXD_KERNEL_AVX2},
    {"neon", FXD_KERNEL_NEON},
};
#define NKERNELS (sizeof kernels / sizeof kernels[0])

int tool_kernel_select(const char *name)
{
    const char *from = "--kernel";
    char have[64] = "";
    size_t i;
    int st;
    if (name == NULL) {
        name = getenv("FXD_KERNEL");
        from = "FXD_KERNEL";
    }
    if (name == NULL || name[0] == '\0')
        return TOOL_EXIT_OK;
    for (i = 0; i < NKERNELS && strcmp(name, kernels[i].name) != 0; i++)
        ;
    if (i == NKERNELS)
        return tool_usage("%s: unknown kernel '%s' (auto, scalar, sse2, avx2 or neon)", from,
                          name);
    st = fxd_remap_set_kernel(kernels[i].k);
    if (st == FXD_OK)
        return TOOL_EXIT_OK;
    for (i = 1; i < NKERNELS; i++) {
        if (fxd_remap_set_kernel(kernels[i].k) != FXD_OK)
            continue;
        if (have[0] != '\0')
            strcat(have, " ");
        strcat(have, kernels[i].name);
    }
    (void)fxd_remap_set_kernel(FXD_KERNEL_AUTO);
    return tool_usage("%s: kernel '%s' is not in this build or CPU (it has: %s)", from, name,
                      have);
}
