/*
 * fuzz_png.c - libFuzzer harness for the PNG reader (fxd_png_decode,
 * src/io/png.c, libpng from memory), from a copy of the input of exactly
 * its size. Built only where the I/O layer has libpng (PNG=1 or auto).
 *
 * Input: a PNG file as it is (its first byte is the signature's 0x89), or
 * a mode byte followed by the file: with bit 0 set the harness first
 * recomputes the CRC-32 of every chunk, which the reader checks
 * (PNG_CRC_ERROR_QUIT) and a mutated file almost never passes, so that the
 * chunk parsing, inflate and unfiltering behind it get fuzzed too.
 *
 * An accepted file gives a GRAY8, RGB24 or RGBA image with a packed
 * stride; the writer encodes it and the reader reads the encoding back to
 * the same pixels. A rejected one gives a negative status and an empty
 * image.
 */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "fxdewarp/io.h"
#include "fxdewarp/mapfile.h"
#include "fxdewarp/status.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

#define ROUNDTRIP_MAX (1u << 20) /* bytes of pixels re-encoded */

static uint32_t be32(const uint8_t *p)
{
    return (uint32_t)p[0] << 24 | (uint32_t)p[1] << 16 | (uint32_t)p[2] << 8 | p[3];
}

/* Chunks after the 8-byte signature: u32 length, type, data, CRC-32 of
 * type and data (big-endian), the CRC of zlib and of the map format. */
static void fix_chunk_crcs(uint8_t *b, size_t n)
{
    size_t pos = 8;
    while (pos + 12u <= n) {
        uint32_t len = be32(b + pos), crc;
        if (len > n - pos - 12u)
            break;
        crc = fxd_crc32(0, b + pos + 4, (size_t)len + 4u);
        b[pos + 8u + len] = (uint8_t)(crc >> 24);
        b[pos + 9u + len] = (uint8_t)(crc >> 16);
        b[pos + 10u + len] = (uint8_t)(crc >> 8);
        b[pos + 11u + len] = (uint8_t)crc;
        pos += 12u + (size_t)len;
    }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    fxd_host_image img, back;
    fxd_image v;
    uint8_t *copy = malloc(size ? size : 1), *enc = NULL;
    size_t n = 0, ch;
    int st;

    unsigned mode = 0;

    if (copy == NULL)
        return 0;
    if (size > 0 && data[0] != 0x89u) {
        mode = data[0];
        data++;
        size--;
    }
    if (size)
        memcpy(copy, data, size);
    if (mode & 1u)
        fix_chunk_crcs(copy, size);
    st = fxd_png_decode(copy, size, &img);
    free(copy);
    if (st != FXD_OK) {
        if (st >= 0 || img.data != NULL || img.width != 0 || !fxd_status_str(st)[0])
            abort();
        return 0;
    }
    ch = img.fmt == FXD_PIX_GRAY8 ? 1 : img.fmt == FXD_PIX_RGB24 ? 3 : img.fmt == FXD_PIX_RGBA ? 4 : 0;
    if (ch == 0 || img.data == NULL || img.width == 0 || img.height == 0 ||
        img.stride != (size_t)img.width * ch)
        abort();
    if (img.stride * img.height <= ROUNDTRIP_MAX) {
        v = fxd_host_image_view(&img);
        if (fxd_png_encode(&v, &enc, &n) != FXD_OK)
            abort();
        if (fxd_png_decode(enc, n, &back) != FXD_OK || back.fmt != img.fmt ||
            back.width != img.width || back.height != img.height ||
            memcmp(back.data, img.data, img.stride * img.height) != 0)
            abort();
        fxd_host_image_free(&back);
        free(enc);
    }
    fxd_host_image_free(&img);
    return 0;
}
