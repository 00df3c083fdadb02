/*
 * json.c - a growing text buffer and JSON numbers; see json.h.
 */
#include "json.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>

void tbuf_printf(tbuf *b, const char *fmt, ...)
{
    va_list ap;
    int n;
    if (b->bad)
        return;
    for (;;) {
        size_t room = b->cap - b->len;
        va_start(ap, fmt);
        n = vsnprintf(b->p ? b->p + b->len : NULL, b->p ? room : 0, fmt, ap);
        va_end(ap);
        if (n < 0) {
            b->bad = 1;
            return;
        }
        if (b->p != NULL && (size_t)n < room) {
            b->len += (size_t)n;
            return;
        }
        {
            size_t cap = b->cap ? b->cap * 2 : 4096;
            char *np;
            while (cap < b->len + (size_t)n + 1)
                cap *= 2;
            np = realloc(b->p, cap);
            if (np == NULL) {
                b->bad = 1;
                return;
            }
            b->p = np;
            b->cap = cap;
        }
    }
}

void tbuf_free(tbuf *b)
{
    free(b->p);
    b->p = NULL;
    b->len = b->cap = 0;
    b->bad = 0;
}

void json_num(tbuf *b, const char *key, double v, const char *fmt)
{
    tbuf_printf(b, ", \"%s\": ", key);
    if (isfinite(v))
        tbuf_printf(b, fmt, v);
    else
        tbuf_printf(b, "null");
}
