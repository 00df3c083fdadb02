/*
 * tests/v4l2fake/fake_common.c - see fake_common.h.
 */
#include "fake_common.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

int fake_fail(int e)
{
    errno = e;
    return -1;
}

uint32_t fake_fourcc(const char *s, size_t n)
{
    if (n == 4 && memcmp(s, "NV12", 4) == 0) return V4L2_PIX_FMT_NV12;
    if (n == 4 && memcmp(s, "GREY", 4) == 0) return V4L2_PIX_FMT_GREY;
    if (n == 4 && memcmp(s, "YUYV", 4) == 0) return V4L2_PIX_FMT_YUYV;
    if (n == 4 && memcmp(s, "UYVY", 4) == 0) return V4L2_PIX_FMT_UYVY;
    if (n == 4 && memcmp(s, "YU12", 4) == 0) return V4L2_PIX_FMT_YUV420;
    return 0;
}

char *fake_header(int fd, const char *magic, char *hdr)
{
    size_t m = strlen(magic);
    ssize_t n = pread(fd, hdr, FAKE_HDR_MAX, 0);
    if (n < (ssize_t)m || memcmp(hdr, magic, m) != 0)
        return NULL;
    hdr[n] = '\0';
    return hdr + m;
}

void fake_tokens(char *text, void (*fn)(void *ctx, char *tok), void *ctx)
{
    char *line, *save = NULL;
    for (line = strtok_r(text, "\n", &save); line != NULL; line = strtok_r(NULL, "\n", &save)) {
        char *tok, *s2 = NULL;
        for (tok = strtok_r(line, " ", &s2); tok != NULL; tok = strtok_r(NULL, " ", &s2))
            fn(ctx, tok);
    }
}

int fake_format_token(const char *tok, uint32_t *fmts, unsigned *n, unsigned max, uint32_t *w,
                      uint32_t *h)
{
    unsigned a, b;
    if (strncmp(tok, "formats=", 8) == 0) {
        const char *q = tok + 8;
        while (*q && *n < max) {
            size_t l = strcspn(q, ",");
            uint32_t fc = fake_fourcc(q, l);
            if (fc)
                fmts[(*n)++] = fc;
            q += l;
            if (*q == ',')
                q++;
        }
        return 1;
    }
    if (sscanf(tok, "size=%ux%u", &a, &b) == 2) {
        *w = a;
        *h = b;
        return 1;
    }
    return 0;
}

int fake_num_token(const char *tok, const fake_num_key *keys, void *obj)
{
    for (; keys->key != NULL; keys++) {
        size_t n = strlen(keys->key);
        if (strncmp(tok, keys->key, n) == 0) {
            *(long *)(void *)((char *)obj + keys->offset) = atol(tok + n);
            return 1;
        }
    }
    return 0;
}

int fake_has_fmt(const uint32_t *fmts, unsigned n, uint32_t fc)
{
    unsigned i;
    for (i = 0; i < n; i++)
        if (fmts[i] == fc)
            return 1;
    return 0;
}

void fake_querycap(struct v4l2_capability *c, const char *driver, const char *card,
                   uint32_t device_caps)
{
    memset(c, 0, sizeof *c);
    snprintf((char *)c->driver, sizeof c->driver, "%s", driver);
    snprintf((char *)c->card, sizeof c->card, "%s", card);
    snprintf((char *)c->bus_info, sizeof c->bus_info, "platform:%s", driver);
    c->version = 0x060100;
    c->device_caps = device_caps;
    c->capabilities = c->device_caps | V4L2_CAP_DEVICE_CAPS;
}

int fake_enum_fmt(struct v4l2_fmtdesc *d, uint32_t type, const uint32_t *fmts, unsigned n)
{
    uint32_t i = d->index;
    if (d->type != type || i >= n)
        return fake_fail(EINVAL);
    memset(d, 0, sizeof *d);
    d->index = i;
    d->type = type;
    d->pixelformat = fmts[i];
    snprintf((char *)d->description, sizeof d->description, "%.4s", (const char *)&fmts[i]);
    return 0;
}

void fake_pix(struct v4l2_pix_format *p, uint32_t fc, uint32_t w, uint32_t h, size_t bpl,
              size_t sizeimage)
{
    memset(p, 0, sizeof *p);
    p->width = w;
    p->height = h;
    p->pixelformat = fc;
    p->field = V4L2_FIELD_NONE;
    p->bytesperline = (uint32_t)bpl;
    p->sizeimage = (uint32_t)sizeimage;
    p->colorspace = V4L2_COLORSPACE_SMPTE170M;
}

int fake_alloc_bufs(int fd, struct v4l2_requestbuffers *r, size_t sizeimage, size_t *bufsize)
{
    if (r->count > FAKE_MAX_BUFS)
        r->count = FAKE_MAX_BUFS;
    if (r->count < 2)
        r->count = 2;
    *bufsize = (sizeimage + 4095u) & ~(size_t)4095u;
    if (ftruncate(fd, fake_buf_offset(r->count, *bufsize)) != 0)
        return fake_fail(ENOMEM);
    return 0;
}

off_t fake_buf_offset(uint32_t i, size_t bufsize)
{
    return FAKE_BASE + (off_t)i * (off_t)bufsize;
}
