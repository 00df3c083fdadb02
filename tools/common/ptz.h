/*
 * tools/common/ptz.h - the pan/tilt/zoom command lines of fxd-cam's live
 * view (docs/tools.md, "Live pan, tilt and zoom").
 *
 * One command per line, words separated by spaces or tabs, '#' starts a
 * comment, blank lines do nothing:
 *
 *   pan D            turn right by D degrees (relative; negative: left)
 *   tilt D           look up by D degrees (relative)
 *   roll D           roll by D degrees (relative)
 *   zoom Z           zoom in by the factor Z (tan(hfov/2) divided by Z; Z < 1 zooms out)
 *   hfov D           set the horizontal field of view to D degrees
 *   set K=V ...      set any of pan, tilt, roll, hfov (degrees, absolute)
 *   reset            back to the view the flags gave
 *
 * Numbers are plain decimals ("10", "-2.5", "1e1"); no hex, inf or nan.
 * Parsing works on bytes in memory (no I/O, no allocation, no global
 * state), so the fuzz harness tests/fuzz/fuzz_ptz.c links it alone.
 */
#ifndef FXD_TOOL_PTZ_H
#define FXD_TOOL_PTZ_H

#include <stddef.h>

/** Longest command line, bytes without the newline. */
#define PTZ_LINE_MAX 256u
/** Largest |angle| a command takes, degrees. */
#define PTZ_ANGLE_MAX 3600.0
/** Zoom factors a command takes. */
#define PTZ_ZOOM_MIN 0.01
#define PTZ_ZOOM_MAX 100.0
/** The horizontal fields of view a view may have, degrees. */
#define PTZ_HFOV_MIN 0.5
#define PTZ_HFOV_MAX 179.0
/** Tilt range, degrees. */
#define PTZ_TILT_MAX 90.0

typedef enum ptz_op {
    PTZ_NOP = 0,    /* blank line or comment */
    PTZ_PAN, PTZ_TILT, PTZ_ROLL, PTZ_ZOOM, PTZ_HFOV, PTZ_SET, PTZ_RESET
} ptz_op;

/* ptz_cmd.have bits of a "set" command */
enum { PTZ_HAVE_PAN = 1u, PTZ_HAVE_TILT = 2u, PTZ_HAVE_ROLL = 4u, PTZ_HAVE_HFOV = 8u };

/** A perspective view's orientation and zoom, degrees. */
typedef struct ptz_view {
    double pan, tilt, roll, hfov;
} ptz_view;

typedef struct ptz_cmd {
    ptz_op op;
    double value;      /* pan, tilt, roll: degrees; zoom: factor; hfov: degrees */
    unsigned have;     /* set: PTZ_HAVE_* */
    ptz_view set;      /* set: the values given */
} ptz_cmd;

/**
 * Parse one line (`len` bytes at `line`, no newline needed; a trailing
 * "\r" is ignored) into *cmd.
 * @return FXD_OK (PTZ_NOP for a blank line or a comment); FXD_E_PARSE for
 *         the syntax: an unknown command or key, a missing, extra or
 *         malformed number, a key given twice, a control byte, a line
 *         longer than PTZ_LINE_MAX; FXD_E_MODEL for a number outside what
 *         the command takes (|angle| > PTZ_ANGLE_MAX, zoom outside
 *         PTZ_ZOOM_MIN..PTZ_ZOOM_MAX, hfov outside PTZ_HFOV_MIN..PTZ_HFOV_MAX);
 *         FXD_E_ARG for NULL. msg (may be NULL) gets a NUL-terminated
 *         reason of at most msg_n bytes.
 */
int ptz_parse(const char *line, size_t len, ptz_cmd *cmd, char *msg, size_t msg_n);

/**
 * Apply `cmd` to *view (reset returns to *home). Pan and roll wrap into
 * (-180, 180]. @return FXD_OK; FXD_E_MODEL when the result leaves the
 * ranges (tilt beyond +-PTZ_TILT_MAX, hfov outside PTZ_HFOV_MIN..MAX), the
 * view then unchanged; FXD_E_ARG for NULL. msg as ptz_parse's.
 */
int ptz_apply(const ptz_view *home, ptz_view *view, const ptz_cmd *cmd, char *msg,
              size_t msg_n);

/** 1 when a and b are the same view. */
int ptz_same(const ptz_view *a, const ptz_view *b);

#endif /* FXD_TOOL_PTZ_H */
