/*
 * fuzz_pnm.c - libFuzzer harness for the PGM/PPM reader (fxd_pnm_decode,
 * src/io/pnm.c), from a copy of the input of exactly its size.
 *
 * An accepted file gives a GRAY8 (P5) or RGB24 (P6) image of a size its
 * bytes can hold, with a packed stride; the writer encodes it and the
 * reader reads the encoding back to the same pixels. A rejected one gives
 * a negative status and an empty image.
 */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "fxdewarp/io.h"
#include "fxdewarp/status.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    fxd_host_image img, back;
    fxd_image v;
    uint8_t *copy = malloc(size ? size : 1), *enc = NULL;
    size_t n = 0, ch;
    int st;

    if (copy == NULL)
        return 0;
    if (size)
        memcpy(copy, data, size);
    st = fxd_pnm_decode(copy, size, &img);
    if (st != FXD_OK) {
        if (st >= 0 || img.data != NULL || img.width != 0 || !fxd_status_str(st)[0])
            abort();
        free(copy);
        return 0;
    }
    ch = img.fmt == FXD_PIX_GRAY8 ? 1 : img.fmt == FXD_PIX_RGB24 ? 3 : 0;
    if (ch == 0 || img.data == NULL || img.width == 0 || img.height == 0 ||
        img.stride != (size_t)img.width * ch || img.stride * img.height > size)
        abort();
    v = fxd_host_image_view(&img);
    if (fxd_pnm_encode(&v, &enc, &n) != FXD_OK)
        abort();
    if (fxd_pnm_decode(enc, n, &back) != FXD_OK || back.fmt != img.fmt ||
        back.width != img.width || back.height != img.height ||
        memcmp(back.data, img.data, img.stride * img.height) != 0)
        abort();
    fxd_host_image_free(&back);
    fxd_host_image_free(&img);
    free(enc);
    free(copy);
    return 0;
}
