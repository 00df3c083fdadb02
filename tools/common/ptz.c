/*
 * ptz.c - fxd-cam's pan/tilt/zoom command lines (see ptz.h). A parser
 * over bytes in memory: every token is bounded by the line, numbers are
 * copied into a small buffer before strtod, and nothing is allocated.
 */
#include "ptz.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fxdewarp/status.h"

#define PI 3.14159265358979323846
#define NUM_MAX 40u  /* longest number token, bytes */

static int say(char *msg, size_t n, int st, const char *text)
{
    if (msg != NULL && n > 0)
        snprintf(msg, n, "%s", text);
    return st;
}

static int is_space(char c)
{
    return c == ' ' || c == '\t';
}

/* Token [*b, *e) after position *p, or 0 at the end of the line. */
static int next_token(const char *s, size_t n, size_t *p, size_t *b, size_t *e)
{
    size_t i = *p;
    while (i < n && is_space(s[i]))
        i++;
    if (i >= n)
        return 0;
    *b = i;
    while (i < n && !is_space(s[i]))
        i++;
    *e = i;
    *p = i;
    return 1;
}

static int tok_is(const char *s, size_t b, size_t e, const char *word)
{
    size_t l = strlen(word);
    return e - b == l && memcmp(s + b, word, l) == 0;
}

/* A plain decimal: [+-] digits [. digits] [e [+-] digits], at least one
 * digit in the mantissa. 0 with *v set, or -1. */
static int parse_number(const char *s, size_t n, double *v)
{
    char buf[NUM_MAX + 1];
    size_t i = 0, digits = 0;
    char *end;
    double d;
    if (n == 0 || n > NUM_MAX)
        return -1;
    if (s[i] == '+' || s[i] == '-')
        i++;
    while (i < n && s[i] >= '0' && s[i] <= '9') {
        i++;
        digits++;
    }
    if (i < n && s[i] == '.') {
        i++;
        while (i < n && s[i] >= '0' && s[i] <= '9') {
            i++;
            digits++;
        }
    }
    if (digits == 0)
        return -1;
    if (i < n && (s[i] == 'e' || s[i] == 'E')) {
        size_t ed = 0;
        i++;
        if (i < n && (s[i] == '+' || s[i] == '-'))
            i++;
        while (i < n && s[i] >= '0' && s[i] <= '9') {
            i++;
            ed++;
        }
        if (ed == 0)
            return -1;
    }
    if (i != n)
        return -1;
    memcpy(buf, s, n);
    buf[n] = '\0';
    d = strtod(buf, &end);
    if (end != buf + n || !isfinite(d))
        return -1;
    *v = d;
    return 0;
}

static int check_value(ptz_op op, double v, char *msg, size_t msg_n)
{
    char m[96];
    switch (op) {
    case PTZ_ZOOM:
        if (!(v >= PTZ_ZOOM_MIN && v <= PTZ_ZOOM_MAX)) {
            snprintf(m, sizeof m, "zoom %g: the factor must be %g..%g", v, PTZ_ZOOM_MIN,
                     PTZ_ZOOM_MAX);
            return say(msg, msg_n, FXD_E_MODEL, m);
        }
        return FXD_OK;
    case PTZ_HFOV:
        if (!(v >= PTZ_HFOV_MIN && v <= PTZ_HFOV_MAX)) {
            snprintf(m, sizeof m, "hfov %g: must be %g..%g degrees", v, PTZ_HFOV_MIN,
                     PTZ_HFOV_MAX);
            return say(msg, msg_n, FXD_E_MODEL, m);
        }
        return FXD_OK;
    default:
        if (!(fabs(v) <= PTZ_ANGLE_MAX)) {
            snprintf(m, sizeof m, "angle %g: at most %g degrees either way", v, PTZ_ANGLE_MAX);
            return say(msg, msg_n, FXD_E_MODEL, m);
        }
        return FXD_OK;
    }
}

int ptz_parse(const char *line, size_t len, ptz_cmd *cmd, char *msg, size_t msg_n)
{
    static const struct { const char *name; ptz_op op; } ops[] = {
        { "pan", PTZ_PAN }, { "tilt", PTZ_TILT }, { "roll", PTZ_ROLL }, { "zoom", PTZ_ZOOM },
        { "hfov", PTZ_HFOV }, { "set", PTZ_SET }, { "reset", PTZ_RESET }
    };
    size_t i, p = 0, b, e;
    unsigned k;
    int st;

    if (line == NULL || cmd == NULL)
        return say(msg, msg_n, FXD_E_ARG, "no line");
    memset(cmd, 0, sizeof *cmd);
    if (len > 0 && line[len - 1] == '\r')
        len--;
    if (len > PTZ_LINE_MAX)
        return say(msg, msg_n, FXD_E_PARSE, "line too long");
    for (i = 0; i < len; i++) {
        unsigned char c = (unsigned char)line[i];
        if (c == '#') {
            len = i;
            break;
        }
        if ((c < 0x20 && c != '\t') || c == 0x7F)
            return say(msg, msg_n, FXD_E_PARSE, "control byte in the line");
    }
    if (!next_token(line, len, &p, &b, &e)) {
        cmd->op = PTZ_NOP;
        return FXD_OK;
    }
    for (k = 0; k < sizeof ops / sizeof ops[0]; k++)
        if (tok_is(line, b, e, ops[k].name))
            break;
    if (k == sizeof ops / sizeof ops[0])
        return say(msg, msg_n, FXD_E_PARSE,
                   "unknown command (pan, tilt, roll, zoom, hfov, set, reset)");
    cmd->op = ops[k].op;

    if (cmd->op == PTZ_RESET) {
        if (next_token(line, len, &p, &b, &e))
            return say(msg, msg_n, FXD_E_PARSE, "reset takes no argument");
        return FXD_OK;
    }
    if (cmd->op == PTZ_SET) {
        static const struct { const char *key; unsigned bit; ptz_op kind; } keys[] = {
            { "pan", PTZ_HAVE_PAN, PTZ_PAN }, { "tilt", PTZ_HAVE_TILT, PTZ_TILT },
            { "roll", PTZ_HAVE_ROLL, PTZ_ROLL }, { "hfov", PTZ_HAVE_HFOV, PTZ_HFOV }
        };
        while (next_token(line, len, &p, &b, &e)) {
            size_t eq = b;
            unsigned j;
            double v;
            while (eq < e && line[eq] != '=')
                eq++;
            if (eq == e)
                return say(msg, msg_n, FXD_E_PARSE, "set takes KEY=VALUE words");
            for (j = 0; j < sizeof keys / sizeof keys[0]; j++)
                if (tok_is(line, b, eq, keys[j].key))
                    break;
            if (j == sizeof keys / sizeof keys[0])
                return say(msg, msg_n, FXD_E_PARSE, "set: unknown key (pan, tilt, roll, hfov)");
            if (cmd->have & keys[j].bit)
                return say(msg, msg_n, FXD_E_PARSE, "set: a key given twice");
            if (parse_number(line + eq + 1, e - eq - 1, &v) != 0)
                return say(msg, msg_n, FXD_E_PARSE, "set: the value is not a number");
            if ((st = check_value(keys[j].kind, v, msg, msg_n)) != FXD_OK)
                return st;
            cmd->have |= keys[j].bit;
            switch (keys[j].kind) {
            case PTZ_PAN: cmd->set.pan = v; break;
            case PTZ_TILT: cmd->set.tilt = v; break;
            case PTZ_ROLL: cmd->set.roll = v; break;
            default: cmd->set.hfov = v; break;
            }
        }
        if (cmd->have == 0)
            return say(msg, msg_n, FXD_E_PARSE, "set needs at least one KEY=VALUE");
        return FXD_OK;
    }
    if (!next_token(line, len, &p, &b, &e))
        return say(msg, msg_n, FXD_E_PARSE, "missing number");
    if (parse_number(line + b, e - b, &cmd->value) != 0)
        return say(msg, msg_n, FXD_E_PARSE, "not a number");
    if (next_token(line, len, &p, &b, &e))
        return say(msg, msg_n, FXD_E_PARSE, "one number only");
    return check_value(cmd->op, cmd->value, msg, msg_n);
}

/* Into (-180, 180]. */
static double wrap180(double a)
{
    a = fmod(a, 360.0);
    if (a > 180.0)
        a -= 360.0;
    else if (a <= -180.0)
        a += 360.0;
    return a;
}

int ptz_apply(const ptz_view *home, ptz_view *view, const ptz_cmd *cmd, char *msg,
              size_t msg_n)
{
    ptz_view v;
    char m[96];
    if (home == NULL || view == NULL || cmd == NULL)
        return say(msg, msg_n, FXD_E_ARG, "no view");
    v = *view;
    switch (cmd->op) {
    case PTZ_NOP: return FXD_OK;
    case PTZ_PAN: v.pan = wrap180(v.pan + cmd->value); break;
    case PTZ_TILT: v.tilt += cmd->value; break;
    case PTZ_ROLL: v.roll = wrap180(v.roll + cmd->value); break;
    case PTZ_HFOV: v.hfov = cmd->value; break;
    case PTZ_ZOOM:
        v.hfov = 2.0 * atan(tan(v.hfov * PI / 360.0) / cmd->value) * 180.0 / PI;
        break;
    case PTZ_SET:
        if (cmd->have & PTZ_HAVE_PAN)
            v.pan = wrap180(cmd->set.pan);
        if (cmd->have & PTZ_HAVE_TILT)
            v.tilt = cmd->set.tilt;
        if (cmd->have & PTZ_HAVE_ROLL)
            v.roll = wrap180(cmd->set.roll);
        if (cmd->have & PTZ_HAVE_HFOV)
            v.hfov = cmd->set.hfov;
        break;
    case PTZ_RESET: v = *home; break;
    default: return say(msg, msg_n, FXD_E_ARG, "unknown operation");
    }
    if (!(fabs(v.tilt) <= PTZ_TILT_MAX)) {
        snprintf(m, sizeof m, "tilt %g: the view would look beyond %g degrees", v.tilt,
                 PTZ_TILT_MAX);
        return say(msg, msg_n, FXD_E_MODEL, m);
    }
    if (!(v.hfov >= PTZ_HFOV_MIN && v.hfov <= PTZ_HFOV_MAX)) {
        snprintf(m, sizeof m, "hfov %g: the field would leave %g..%g degrees", v.hfov,
                 PTZ_HFOV_MIN, PTZ_HFOV_MAX);
        return say(msg, msg_n, FXD_E_MODEL, m);
    }
    *view = v;
    return FXD_OK;
}

int ptz_same(const ptz_view *a, const ptz_view *b)
{
    return a->pan == b->pan && a->tilt == b->tilt && a->roll == b->roll && a->hfov == b->hfov;
}
