/*
 * calib_internal.h - what the calibration files' parsers share
 * (calib_csv.c, calib_coeffs.c): their unit words and their lists of
 * blank- or comma-separated words. Internal: not installed.
 */
#ifndef FXD_CALIB_INTERNAL_H
#define FXD_CALIB_INTERNAL_H

#include <stddef.h>

/* The unit of the word s[0..n): image "px" or "mm", object "mm", "cm" or
 * "m" (fxd_calib_image_unit, fxd_calib_object_unit); -1 for another word. */
int fxdi_calib_image_unit(const char *s, size_t n);
int fxdi_calib_object_unit(const char *s, size_t n);

/* The next word of s[*i..n), blanks and commas between words: 1 with the
 * word at s[*i..*end), or 0 when none is left (*i then n). */
int fxdi_calib_word(const char *s, size_t n, size_t *i, size_t *end);

#endif /* FXD_CALIB_INTERNAL_H */
