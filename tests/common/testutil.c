/*
 * testutil.c - see testutil.h.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "testutil.h"
#include "fxdewarp/mapfile.h"

void tu_rng_seed(tu_rng *r, uint64_t seed)
{
    r->s = seed * 0x9E3779B97F4A7C15ull + 1u;
}

uint32_t tu_rng_u32(tu_rng *r)
{
    r->s ^= r->s >> 12;
    r->s ^= r->s << 25;
    r->s ^= r->s >> 27;
    return (uint32_t)((r->s * 0x2545F4914F6CDD1Dull) >> 32);
}

uint32_t tu_rng_below(tu_rng *r, uint32_t n)
{
    return (uint32_t)(((uint64_t)tu_rng_u32(r) * n) >> 32);
}

double tu_rng_unit(tu_rng *r)
{
    return tu_rng_u32(r) / 4294967296.0;
}

uint32_t tu_hash3(uint32_t a, uint32_t b, uint32_t c)
{
    uint32_t h = a * 0x9E3779B1u ^ (b + 0x7F4A7C15u) * 0x85EBCA77u ^ c * 0xC2B2AE3Du;
    h ^= h >> 15;
    h *= 0x2C1B3C6Du;
    h ^= h >> 12;
    h *= 0x297A2D39u;
    h ^= h >> 15;
    return h;
}

void tu_buf_alloc(tu_buf *b, size_t len, uint8_t fill)
{
    b->raw = malloc(len + 2 * TU_GUARD);
    if (b->raw == NULL)
        abort();
    memset(b->raw, TU_CANARY, TU_GUARD);
    memset(b->raw + TU_GUARD + len, TU_CANARY, TU_GUARD);
    b->p = b->raw + TU_GUARD;
    b->len = len;
    memset(b->p, fill, len);
}

int tu_buf_guards_ok(const tu_buf *b)
{
    size_t i;
    for (i = 0; i < TU_GUARD; i++)
        if (b->raw[i] != TU_CANARY || b->p[b->len + i] != TU_CANARY)
            return 0;
    return 1;
}

void tu_buf_free(tu_buf *b)
{
    free(b->raw);
    b->raw = b->p = NULL;
}

void tu_image_alloc(tu_image *t, fxd_pixfmt fmt, uint32_t w, uint32_t h, size_t pad)
{
    unsigned i, n = fxd_pixfmt_planes(fmt);
    size_t total = 0, off = 0;
    memset(t, 0, sizeof *t);
    for (i = 0; i < n; i++) {
        uint32_t pw, ph;
        fxd_plane_dims(fmt, i, w, h, &pw, &ph);
        total += ((size_t)pw * fxd_pixfmt_plane_bpp(fmt, i) + pad) * ph;
    }
    tu_buf_alloc(&t->buf, total, TU_CANARY);
    t->pad = pad;
    t->img.fmt = fmt;
    t->img.width = w;
    t->img.height = h;
    for (i = 0; i < n; i++) {
        uint32_t pw, ph, y;
        fxd_plane_dims(fmt, i, w, h, &pw, &ph);
        t->img.data[i] = t->buf.p + off;
        t->img.stride[i] = (size_t)pw * fxd_pixfmt_plane_bpp(fmt, i) + pad;
        for (y = 0; y < ph; y++)
            memset(t->img.data[i] + y * t->img.stride[i], 0, (size_t)pw * fxd_pixfmt_plane_bpp(fmt, i));
        off += t->img.stride[i] * ph;
    }
}

void tu_image_randomize(tu_image *t, tu_rng *r)
{
    unsigned i, n = fxd_pixfmt_planes(t->img.fmt);
    for (i = 0; i < n; i++) {
        uint32_t pw, ph, x, y;
        size_t row;
        fxd_plane_dims(t->img.fmt, i, t->img.width, t->img.height, &pw, &ph);
        row = (size_t)pw * fxd_pixfmt_plane_bpp(t->img.fmt, i);
        for (y = 0; y < ph; y++)
            for (x = 0; x < row; x++)
                t->img.data[i][y * t->img.stride[i] + x] = (uint8_t)tu_rng_u32(r);
    }
}

int tu_image_guards_ok(const tu_image *t)
{
    unsigned i, n = fxd_pixfmt_planes(t->img.fmt);
    if (!tu_buf_guards_ok(&t->buf))
        return 0;
    for (i = 0; i < n; i++) {
        uint32_t pw, ph, y;
        size_t row, k;
        fxd_plane_dims(t->img.fmt, i, t->img.width, t->img.height, &pw, &ph);
        row = (size_t)pw * fxd_pixfmt_plane_bpp(t->img.fmt, i);
        for (y = 0; y < ph; y++)
            for (k = 0; k < t->pad; k++)
                if (t->img.data[i][y * t->img.stride[i] + row + k] != TU_CANARY)
                    return 0;
    }
    return 1;
}

int tu_image_equal(const fxd_image *a, const fxd_image *b)
{
    unsigned i, n = fxd_pixfmt_planes(a->fmt);
    if (a->fmt != b->fmt || a->width != b->width || a->height != b->height)
        return 0;
    for (i = 0; i < n; i++) {
        uint32_t pw, ph, y;
        fxd_plane_dims(a->fmt, i, a->width, a->height, &pw, &ph);
        for (y = 0; y < ph; y++)
            if (memcmp(a->data[i] + y * a->stride[i], b->data[i] + y * b->stride[i],
                       (size_t)pw * fxd_pixfmt_plane_bpp(a->fmt, i)) != 0)
                return 0;
    }
    return 1;
}

void tu_image_free(tu_image *t)
{
    tu_buf_free(&t->buf);
}

void tu_put16(uint8_t *p, uint32_t v)
{
    p[0] = (uint8_t)v;
    p[1] = (uint8_t)(v >> 8);
}

void tu_put32(uint8_t *p, uint32_t v)
{
    p[0] = (uint8_t)v;
    p[1] = (uint8_t)(v >> 8);
    p[2] = (uint8_t)(v >> 16);
    p[3] = (uint8_t)(v >> 24);
}

void tu_map_fix_crc(uint8_t *map, size_t len)
{
    uint32_t fsize = (uint32_t)map[16] | (uint32_t)map[17] << 8 | (uint32_t)map[18] << 16 |
                     (uint32_t)map[19] << 24;
    if (fsize > len)
        fsize = (uint32_t)len;
    if (fsize >= FXD_MAP_HEADER_SIZE)
        tu_put32(map + FXD_MAP_OFF_PAYLOAD_CRC,
                 fxd_crc32(0, map + FXD_MAP_HEADER_SIZE, fsize - FXD_MAP_HEADER_SIZE));
    tu_put32(map + FXD_MAP_OFF_HEADER_CRC, fxd_crc32(0, map, FXD_MAP_OFF_HEADER_CRC));
}

uint8_t *tu_aligned_copy(const void *src, size_t len)
{
    void *p = NULL;
    if (posix_memalign(&p, 64, len ? len : 1) != 0)
        abort();
    memcpy(p, src, len);
    return p;
}

size_t tu_doc_hexdump(const char *begin, const char *end, uint8_t *out, size_t cap)
{
    static const char *const paths[] = {"docs/mapfile.md", "../docs/mapfile.md",
                                        "../../docs/mapfile.md"};
    char line[512];
    FILE *fp = NULL;
    size_t n = 0, i;
    int in = 0;
    for (i = 0; i < 3 && fp == NULL; i++)
        fp = fopen(paths[i], "r");
    if (fp == NULL)
        return 0;
    while (fgets(line, sizeof line, fp)) {
        char *p;
        if (strstr(line, begin)) {
            in = 1;
            continue;
        }
        if (strstr(line, end))
            break;
        if (!in || (p = strchr(line, ':')) == NULL || line[0] < '0' || line[0] > '9')
            continue;
        for (p++, i = 0; i < 16; i++) { /* 16 bytes a line, then a note */
            unsigned v;
            int used;
            if (sscanf(p, " %2x%n", &v, &used) != 1)
                break;
            if (n == cap) {
                fclose(fp);
                return (size_t)-1;
            }
            out[n++] = (uint8_t)v;
            p += used;
        }
    }
    fclose(fp);
    return n;
}
