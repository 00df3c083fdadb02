/*
 * fuzz_ptz.c - libFuzzer harness for fxd-cam's pan/tilt/zoom command
 * parser (ptz_parse, ptz_apply: tools/common/ptz.c). Build and run: make
 * fuzz-run (clang -fsanitize=fuzzer,address,undefined).
 *
 * The input is split into lines as fxd-cam splits its command stream.
 * Besides "no crash, no sanitizer report", it checks what the parser
 * promises: a rejected line gives a negative status and a non-empty,
 * NUL-terminated message; an accepted one a known operation; and the view
 * that accepted commands build stays finite and inside its ranges
 * (pan and roll in (-180, 180], |tilt| <= 90, hfov 0.5..179).
 */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "../../tools/common/ptz.h"
#include "fxdewarp/status.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static void check_view(const ptz_view *v)
{
    if (!isfinite(v->pan) || !isfinite(v->tilt) || !isfinite(v->roll) || !isfinite(v->hfov))
        abort();
    if (!(v->pan > -180.0 && v->pan <= 180.0) || !(v->roll > -180.0 && v->roll <= 180.0) ||
        !(fabs(v->tilt) <= PTZ_TILT_MAX) || !(v->hfov >= PTZ_HFOV_MIN && v->hfov <= PTZ_HFOV_MAX))
        abort();
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const ptz_view home = { 0.0, 0.0, 0.0, 90.0 };
    ptz_view v = home, before;
    size_t p = 0;
    while (p < size) {
        const uint8_t *nl = memchr(data + p, '\n', size - p);
        size_t len = nl ? (size_t)(nl - (data + p)) : size - p;
        ptz_cmd c;
        char msg[128];
        int st;
        memset(msg, 0x55, sizeof msg);
        st = ptz_parse((const char *)data + p, len, &c, msg, sizeof msg);
        if (st != FXD_OK) {
            if (st >= 0 || !memchr(msg, 0, sizeof msg) || msg[0] == '\0')
                abort();
        } else {
            if (c.op < PTZ_NOP || c.op > PTZ_RESET)
                abort();
            before = v;
            memset(msg, 0x55, sizeof msg);
            st = ptz_apply(&home, &v, &c, msg, sizeof msg);
            if (st != FXD_OK) {
                if (st >= 0 || !memchr(msg, 0, sizeof msg) || msg[0] == '\0' ||
                    !ptz_same(&v, &before))
                    abort();
            }
            check_view(&v);
        }
        p += len + 1;
    }
    return 0;
}
