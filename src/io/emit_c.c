/*
 * emit_c.c - a map file as C source: a const, 16-byte aligned byte array
 * that a firmware build compiles into flash and hands to fxd_map_open().
 *
 * The text is built in a growing malloc'ed buffer. Before emitting, the
 * bytes are validated with fxd_map_open() (from an aligned copy when the
 * caller's buffer is not aligned), so a firmware never ships a map the
 * core would refuse, and the header comment can say what the map is.
 */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fxdewarp/config.h"
#include "fxdewarp/io.h"
#include "fxdewarp/mapfile.h"
#include "fxdewarp/status.h"

#define BYTES_PER_LINE 12u

/* ---- A growing text buffer ------------------------------------------------ */

typedef struct sbuf {
    char *p;
    size_t len, cap;
    int status; /* FXD_OK until an allocation or size check fails */
} sbuf;

static int sb_reserve(sbuf *b, size_t extra)
{
    size_t need, cap;
    char *np;
    if (b->status != FXD_OK)
        return b->status;
    if (extra > (size_t)-1 - 1u - b->len)
        return b->status = FXD_E_OVERFLOW;
    need = b->len + extra + 1u; /* + NUL */
    if (need <= b->cap)
        return FXD_OK;
    cap = b->cap != 0u ? b->cap : 4096u;
    while (cap < need)
        cap = cap <= (size_t)-1 / 2u ? cap * 2u : need;
    np = (char *)realloc(b->p, cap);
    if (np == NULL)
        return b->status = FXD_E_NOMEM;
    b->p = np;
    b->cap = cap;
    return FXD_OK;
}

static void sb_put(sbuf *b, const char *s, size_t n)
{
    if (sb_reserve(b, n) != FXD_OK)
        return;
    memcpy(b->p + b->len, s, n);
    b->len += n;
    b->p[b->len] = '\0';
}

static void sb_puts(sbuf *b, const char *s)
{
    sb_put(b, s, strlen(s));
}

#if defined(__GNUC__)
__attribute__((format(printf, 2, 3)))
#endif
static void sb_printf(sbuf *b, const char *fmt, ...)
{
    char tmp[512];
    va_list ap;
    int n;
    va_start(ap, fmt);
    n = vsnprintf(tmp, sizeof tmp, fmt, ap);
    va_end(ap);
    if (n < 0 || (size_t)n >= sizeof tmp) { /* our formats are all short */
        if (b->status == FXD_OK)
            b->status = FXD_E_OVERFLOW;
        return;
    }
    sb_put(b, tmp, (size_t)n);
}

/* ---- Names ------------------------------------------------------------------ */

/* Keywords of C99, C11 and C23: a name that is one would not compile. */
static const char *const c_keywords[] = {
    "auto", "break", "case", "char", "const", "continue", "default", "do", "double",
    "else", "enum", "extern", "float", "for", "goto", "if", "inline", "int", "long",
    "register", "restrict", "return", "short", "signed", "sizeof", "static", "struct",
    "switch", "typedef", "union", "unsigned", "void", "volatile", "while",
    "alignas", "alignof", "bool", "constexpr", "false", "nullptr", "static_assert",
    "thread_local", "true", "typeof", "typeof_unqual"
};

static int is_alpha_(int c)
{
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_';
}

static int is_digit(int c)
{
    return c >= '0' && c <= '9';
}

/* A C identifier a program may define: [A-Za-z_][A-Za-z0-9_]*, not a
 * keyword, not reserved for the implementation (__x, _X). */
static int valid_c_name(const char *name)
{
    size_t i;
    if (name == NULL || !is_alpha_((unsigned char)name[0]))
        return 0;
    if (name[0] == '_' && (name[1] == '_' || (name[1] >= 'A' && name[1] <= 'Z')))
        return 0;
    for (i = 1; name[i] != '\0'; i++)
        if (!is_alpha_((unsigned char)name[i]) && !is_digit((unsigned char)name[i]))
            return 0;
    for (i = 0; i < sizeof c_keywords / sizeof c_keywords[0]; i++)
        if (strcmp(name, c_keywords[i]) == 0)
            return 0;
    return 1;
}

/* ---- The header comment ------------------------------------------------------ */

static const char *efmt_name(unsigned f)
{
    switch (f) {
    case FXD_EFMT_COORD_U16: return "COORD u16";
    case FXD_EFMT_COORD_U24: return "COORD u24";
    case FXD_EFMT_WEIGHTS_U16: return "WEIGHTS u16";
    default: return "?";
    }
}

static const char *siting_name(unsigned s)
{
    switch (s) {
    case FXD_SITING_CENTER: return "centre (C420jpeg)";
    case FXD_SITING_LEFT: return "left (C420mpeg2)";
    case FXD_SITING_TOPLEFT: return "top-left (C420paldv)";
    case FXD_SITING_422: return "4:2:2, co-sited left (packed YUYV/UYVY)";
    default: return "none";
    }
}

static void put_plane(sbuf *b, const char *what, const fxd_map_plane *mp)
{
    if (mp->type == FXD_SECT_MESH) {
        sb_printf(b, " *   %s: %lux%lu mesh, a vertex every %u px (%lux%lu %s vertices), "
                     "F = %u (1/%lu px), %lu span list entries\n",
                  what, (unsigned long)mp->width, (unsigned long)mp->height,
                  1u << mp->mesh_step, (unsigned long)mp->grid_width,
                  (unsigned long)mp->grid_height,
                  mp->entry_format == FXD_EFMT_VERTEX_S16 ? "s16" : "s24",
                  (unsigned)mp->frac_bits, 1ul << mp->frac_bits,
                  (unsigned long)mp->span_list_len);
        return;
    }
    sb_printf(b, " *   %s: %lux%lu entries, %s, F = %u (1/%lu px)", what,
              (unsigned long)mp->width, (unsigned long)mp->height,
              efmt_name(mp->entry_format), (unsigned)mp->frac_bits,
              1ul << mp->frac_bits);
    if (mp->type == FXD_SECT_WEIGHTS)
        sb_printf(b, ", weights Q0.%u", (unsigned)mp->weight_bits);
    sb_puts(b, "\n");
}

/* Provenance text inside a block comment: one " *   " line per text line;
 * "*" followed by "/" is broken up and bytes outside printable ASCII become
 * '?', so the comment cannot end early and the file stays ASCII. */
static void put_text(sbuf *b, const char *t, size_t n)
{
    size_t i = 0;
    while (i < n) {
        sb_puts(b, " *   ");
        for (; i < n && t[i] != '\n'; i++) {
            unsigned char c = (unsigned char)t[i];
            char ch = (c >= 0x20u && c < 0x7Fu) || c == '\t' ? (char)c : '?';
            sb_put(b, &ch, 1);
            if (c == '*' && i + 1u < n && t[i + 1u] == '/')
                sb_put(b, " ", 1);
        }
        sb_puts(b, "\n");
        if (i < n)
            i++; /* the newline */
    }
}

static void put_header(sbuf *b, const char *name, size_t len, const fxd_map *m)
{
    const unsigned align = (unsigned)FXD_MAP_ALIGN;
    sb_printf(b, "/*\n * %s - an fxdewarp map file as a C array.\n"
                 " * Generated by fxd_map_emit_c: regenerate it from the map file rather\n"
                 " * than edit it.\n *\n",
              name);
    sb_printf(b, " * %lu bytes", (unsigned long)len);
    if (len != m->size)
        sb_printf(b, " (the map file is %lu; the rest is padding)", (unsigned long)m->size);
    sb_printf(b, ", map format v%u.%u: output %lux%lu from a %lux%lu source.\n",
              (unsigned)m->version_major, (unsigned)m->version_minor,
              (unsigned long)m->out_width, (unsigned long)m->out_height,
              (unsigned long)m->src_width, (unsigned long)m->src_height);
    put_plane(b, "full plane", &m->full);
    if (m->chroma.type != 0u)
        put_plane(b, "chroma planes", &m->chroma);
    sb_printf(b, " *   chroma siting: %s\n", siting_name(m->chroma_siting));
    if (m->text != NULL && m->text_len > 0u) {
        sb_puts(b, " * Provenance (the map's TEXT section):\n");
        put_text(b, m->text, m->text_len);
    }
    sb_printf(b, " *\n * Use: compile this file into the firmware; the array is const, so it\n"
                 " * stays in flash (.rodata), and fxd_map_open() validates it in place,\n"
                 " * without a copy:\n *\n"
                 " *   extern const uint8_t %s[];\n"
                 " *   extern const size_t %s_len;\n"
                 " *   fxd_map map;\n"
                 " *   int st = fxd_map_open(&map, %s, %s_len);\n *\n",
              name, name, name, name);
    sb_printf(b, " * fxd_map_open() needs the array aligned to FXD_MAP_ALIGN (%u bytes).\n"
                 " * C99 has no way to say so: GCC and Clang get an attribute, C11\n"
                 " * compilers _Alignas, MSVC __declspec(align). Any other compiler needs\n"
                 " * its own directive (IAR: #pragma data_alignment=%u; armcc: __align(%u))\n"
                 " * or a linker-script placement; without one, fxd_map_open() returns\n"
                 " * FXD_E_ALIGN rather than read a misaligned map.\n */\n",
              align, align, align);
}

/* ---- The array ------------------------------------------------------------------ */

static void put_array(sbuf *b, const char *name, const uint8_t *map, size_t len)
{
    static const char hex[] = "0123456789abcdef";
    const unsigned align = (unsigned)FXD_MAP_ALIGN;
    unsigned long n = (unsigned long)len;
    size_t i;

    sb_puts(b, "#include <stddef.h>\n#include <stdint.h>\n\n"
               "#ifdef __cplusplus\nextern \"C\" {\n#endif\n");
    sb_printf(b, "extern const uint8_t %s[%lu];\nextern const size_t %s_len;\n"
                 "#ifdef __cplusplus\n}\n#endif\n\n", name, n, name);
    sb_printf(b, "#if defined(__GNUC__) || defined(__clang__)\n"
                 "const uint8_t %s[%lu] __attribute__((aligned(%u))) = {\n", name, n, align);
    sb_printf(b, "#elif defined(__STDC_VERSION__) && __STDC_VERSION__ >= 201112L\n"
                 "_Alignas(%u) const uint8_t %s[%lu] = {\n", align, name, n);
    sb_printf(b, "#elif defined(_MSC_VER)\n"
                 "__declspec(align(%u)) const uint8_t %s[%lu] = {\n", align, name, n);
    sb_printf(b, "#else\n/* No alignment directive known for this compiler: see above. */\n"
                 "const uint8_t %s[%lu] = {\n#endif\n", name, n);

    /* 12 bytes per line: "    0x89, 0x46, ..." (6 characters a byte). */
    if (len > ((size_t)-1 - b->len) / 7u) {
        b->status = FXD_E_OVERFLOW;
        return;
    }
    if (sb_reserve(b, len * 6u + (len / BYTES_PER_LINE + 1u) * 5u) != FXD_OK)
        return;
    for (i = 0; i < len; i++) {
        char cell[6];
        unsigned v = map[i];
        if (i % BYTES_PER_LINE == 0u)
            sb_put(b, "   ", 3);
        cell[0] = ' ';
        cell[1] = '0';
        cell[2] = 'x';
        cell[3] = hex[v >> 4];
        cell[4] = hex[v & 15u];
        cell[5] = ',';
        sb_put(b, cell, 6);
        if (i % BYTES_PER_LINE == BYTES_PER_LINE - 1u || i + 1u == len)
            sb_put(b, "\n", 1);
    }
    sb_printf(b, "};\n\nconst size_t %s_len = %lu;\n", name, n);
}

/* ---- Entry point --------------------------------------------------------------- */

int fxd_map_emit_c(const char *name, const uint8_t *map, size_t len, char **out, size_t *out_len)
{
    sbuf b = { NULL, 0, 0, FXD_OK };
    uint8_t *copy = NULL;
    const uint8_t *view = map;
    fxd_map m;
    int st;

    if (out != NULL)
        *out = NULL;
    if (out_len != NULL)
        *out_len = 0;
    if (out == NULL || out_len == NULL || map == NULL || len == 0u || !valid_c_name(name))
        return FXD_E_ARG;
    if (len > 0xFFFFFFFFul) /* a map declares its size in 32 bits */
        return FXD_E_SIZE;

    /* Validate as the firmware will; the header comment reports the handle. */
    if ((uintptr_t)map % FXD_MAP_ALIGN != 0u) {
        void *p = NULL;
        size_t al = FXD_MAP_ALIGN < sizeof(void *) ? sizeof(void *) : FXD_MAP_ALIGN;
        if (posix_memalign(&p, al, len) != 0)
            return FXD_E_NOMEM;
        copy = (uint8_t *)p;
        memcpy(copy, map, len);
        view = copy;
    }
    st = fxd_map_open(&m, view, len);
    if (st == FXD_OK) {
        put_header(&b, name, len, &m);
        put_array(&b, name, map, len);
        st = b.status;
    }
    free(copy);
    if (st != FXD_OK) {
        free(b.p);
        return st;
    }
    *out = b.p;
    *out_len = b.len;
    return FXD_OK;
}
