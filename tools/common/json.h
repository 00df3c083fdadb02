/*
 * tools/common/json.h - a text buffer grown by printf-style appends, and
 * the JSON pieces the tools' machine-readable outputs are made of
 * (fxd-bench --json). The buffer serves any text a tool builds before it
 * writes it atomically (fxd-calib's CSV outputs).
 */
#ifndef FXD_TOOL_JSON_H
#define FXD_TOOL_JSON_H

#include <stddef.h>

#include "tool.h"

/* Start it zeroed ({ NULL, 0, 0, 0 }). A failed allocation sticks: the
 * appends after it do nothing and `bad` says so, for one check at the end. */
typedef struct tbuf {
    char *p;        /* the text, NUL-terminated once anything was appended */
    size_t len, cap;
    int bad;
} tbuf;

/** Append printf-style text. */
void tbuf_printf(tbuf *b, const char *fmt, ...) TOOL_PRINTF(2, 3);

/** Free the text; the buffer is empty again. */
void tbuf_free(tbuf *b);

/** A member ", \"KEY\": V" of a JSON object, V printed with the printf
 *  format `fmt` (one double), or null when V is not finite (JSON has no
 *  infinity and no NaN). */
void json_num(tbuf *b, const char *key, double v, const char *fmt);

#endif /* FXD_TOOL_JSON_H */
