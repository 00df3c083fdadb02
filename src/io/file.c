/*
 * file.c - whole-file reads into aligned buffers, atomic file writes.
 *
 * An atomic write goes to ".<name>.tmp.XXXXXX" beside the target, created
 * with O_EXCL, is fsync'ed and renamed over the target. Every failure path
 * removes the temporary, so the target is either the old file or the whole
 * new one and nothing else is left in the directory.
 */
#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "fxdewarp/io.h"
#include "fxdewarp/status.h"

#define READ_CHUNK_MAX ((size_t)1 << 30)   /* largest single read() */
#define READ_CAP_START ((size_t)64 * 1024)
#define TMP_SUFFIX ".tmp.XXXXXX"
#define TMP_NAME_MAX 200u                  /* bytes of the target name kept in the temporary's */
#define TMP_TRIES 100

static int is_stdio_path(const char *path)
{
    return path[0] == '-' && path[1] == '\0';
}

static uint8_t *alloc_aligned(size_t n)
{
    void *p = NULL;
    size_t align = FXD_MAP_ALIGN;
    if (align < sizeof(void *))
        align = sizeof(void *);
    if (posix_memalign(&p, align, n == 0 ? 1 : n) != 0)
        return NULL;
    return (uint8_t *)p;
}

static int close_keep_errno(int fd)
{
    int e = errno, rc = close(fd);
    errno = e;
    return rc;
}

int fxd_file_read(const char *path, size_t max_len, uint8_t **out, size_t *out_len)
{
    struct stat st;
    uint8_t *buf;
    size_t cap, len = 0;
    /* We read up to max_len + 1 bytes: one more than allowed proves "too big". */
    size_t limit = max_len < (size_t)-1 ? max_len + 1 : max_len;
    int fd, own, status = FXD_OK;

    if (path == NULL || out == NULL || out_len == NULL)
        return FXD_E_ARG;
    *out = NULL;
    *out_len = 0;

    if (is_stdio_path(path)) {
        fd = STDIN_FILENO;
        own = 0;
    } else {
        do
            fd = open(path, O_RDONLY | O_CLOEXEC);
        while (fd < 0 && errno == EINTR);
        if (fd < 0)
            return FXD_E_IO;
        own = 1;
    }

    cap = READ_CAP_START;
    if (fstat(fd, &st) == 0 && S_ISREG(st.st_mode) && st.st_size >= 0) {
        if ((uintmax_t)st.st_size > (uintmax_t)max_len) {
            if (own)
                close_keep_errno(fd);
            return FXD_E_SIZE;
        }
        cap = (size_t)st.st_size + 1; /* +1: the read that sees EOF */
    }
    if (cap > limit)
        cap = limit;
    if (cap == 0)
        cap = 1;

    buf = alloc_aligned(cap);
    if (buf == NULL) {
        if (own)
            close_keep_errno(fd);
        return FXD_E_NOMEM;
    }

    for (;;) {
        size_t want;
        ssize_t n;
        if (len == cap) {
            size_t ncap;
            uint8_t *nbuf;
            if (cap >= limit) {
                status = FXD_E_SIZE;
                break;
            }
            ncap = cap <= limit / 2 ? cap * 2 : limit;
            nbuf = alloc_aligned(ncap);
            if (nbuf == NULL) {
                status = FXD_E_NOMEM;
                break;
            }
            memcpy(nbuf, buf, len);
            free(buf);
            buf = nbuf;
            cap = ncap;
        }
        want = cap - len;
        if (want > READ_CHUNK_MAX)
            want = READ_CHUNK_MAX;
        n = read(fd, buf + len, want);
        if (n < 0) {
            if (errno == EINTR)
                continue;
            status = FXD_E_IO;
            break;
        }
        if (n == 0)
            break;
        len += (size_t)n;
        if (len > max_len) {
            status = FXD_E_SIZE;
            break;
        }
    }

    if (own && close_keep_errno(fd) != 0 && status == FXD_OK)
        status = FXD_E_IO;
    if (status != FXD_OK) {
        int e = errno;
        free(buf);
        errno = e;
        return status;
    }
    *out = buf;
    *out_len = len;
    return FXD_OK;
}

/* ---- Atomic writes ------------------------------------------------------ */

/* A 64-bit mix (splitmix64) of time, pid, a counter and an address: only
 * has to make collisions rare, O_EXCL makes them harmless. */
static uint64_t tmp_random(void)
{
    static uint64_t counter;
    struct timespec ts;
    uint64_t z;
    ts.tv_sec = 0;
    ts.tv_nsec = 0;
    (void)clock_gettime(CLOCK_REALTIME, &ts);
    counter += 0x9E3779B97F4A7C15ull;
    z = counter ^ ((uint64_t)ts.tv_sec << 32) ^ (uint64_t)ts.tv_nsec
        ^ ((uint64_t)getpid() << 16) ^ (uint64_t)(uintptr_t)&ts;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

static void tmp_fill(char *x6)
{
    static const char chars[] =
        "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789";
    uint64_t r = tmp_random();
    int i;
    for (i = 0; i < 6; i++) {
        x6[i] = chars[r % 62u];
        r /= 62u;
    }
}

static void atomic_clear(fxd_atomic_file *af)
{
    af->fp = NULL;
    af->tmp_path = NULL;
    af->path = NULL;
}

static void atomic_release(fxd_atomic_file *af)
{
    free(af->tmp_path);
    free(af->path);
    atomic_clear(af);
}

static char *dup_str(const char *s)
{
    size_t n = strlen(s) + 1;
    char *d = (char *)malloc(n);
    if (d != NULL)
        memcpy(d, s, n);
    return d;
}

int fxd_atomic_open(fxd_atomic_file *af, const char *path)
{
    const char *slash, *name;
    size_t dirlen, namelen, tlen;
    struct stat st;
    mode_t keep_mode = 0;
    int have_mode = 0, fd = -1, tries, e;
    char *tmp, *x6;

    if (af == NULL)
        return FXD_E_ARG;
    atomic_clear(af);
    if (path == NULL || path[0] == '\0')
        return FXD_E_ARG;

    af->path = dup_str(path);
    if (af->path == NULL)
        return FXD_E_NOMEM;
    if (is_stdio_path(path)) {
        af->fp = stdout;
        return FXD_OK;
    }

    slash = strrchr(path, '/');
    dirlen = slash != NULL ? (size_t)(slash - path) + 1 : 0;
    name = path + dirlen;
    namelen = strlen(name);
    if (namelen == 0) {           /* "dir/": no file name */
        atomic_release(af);
        return FXD_E_ARG;
    }
    if (stat(path, &st) == 0) {
        if (S_ISDIR(st.st_mode)) {
            atomic_release(af);
            errno = EISDIR;
            return FXD_E_IO;
        }
        /* A device, FIFO or socket cannot be replaced by a renamed file
         * (that would put a regular file in place of /dev/full, say): it
         * is written directly, as stdout is, and not atomically. */
        if (!S_ISREG(st.st_mode)) {
            af->fp = fopen(path, "wb");
            if (af->fp == NULL) {
                e = errno;
                atomic_release(af);
                errno = e;
                return FXD_E_IO;
            }
            return FXD_OK;
        }
        keep_mode = st.st_mode & 0777;
        have_mode = 1;
    }
    if (namelen > TMP_NAME_MAX)
        namelen = TMP_NAME_MAX;

    tlen = dirlen + 1 + namelen + sizeof(TMP_SUFFIX);
    tmp = (char *)malloc(tlen);
    if (tmp == NULL) {
        atomic_release(af);
        return FXD_E_NOMEM;
    }
    memcpy(tmp, path, dirlen);
    tmp[dirlen] = '.';
    memcpy(tmp + dirlen + 1, name, namelen);
    memcpy(tmp + dirlen + 1 + namelen, TMP_SUFFIX, sizeof(TMP_SUFFIX));
    x6 = tmp + tlen - 7;

    /* A new file gets 0644 minus the umask from the kernel itself; an
     * existing target's permission bits are copied with fchmod. */
    for (tries = 0; tries < TMP_TRIES; tries++) {
        tmp_fill(x6);
        fd = open(tmp, O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC,
                  have_mode ? (mode_t)0600 : (mode_t)0644);
        if (fd >= 0 || (errno != EEXIST && errno != EINTR))
            break;
    }
    if (fd < 0) {
        e = errno;
        free(tmp);
        atomic_release(af);
        errno = e;
        return FXD_E_IO;
    }
    af->tmp_path = tmp;
    if (have_mode && fchmod(fd, keep_mode) != 0) {
        e = errno;
        close(fd);
        unlink(tmp);
        atomic_release(af);
        errno = e;
        return FXD_E_IO;
    }
    af->fp = fdopen(fd, "wb");
    if (af->fp == NULL) {
        e = errno;
        close(fd);
        unlink(tmp);
        atomic_release(af);
        errno = e;
        return FXD_E_IO;
    }
    return FXD_OK;
}

/* Best effort: make the rename itself durable. */
static void sync_parent_dir(const char *path)
{
    const char *slash = strrchr(path, '/');
    char *dir;
    size_t n;
    int fd;
    if (slash == NULL) {
        dir = dup_str(".");
    } else {
        n = (size_t)(slash - path);
        if (n == 0)
            n = 1;              /* "/name": the root */
        dir = (char *)malloc(n + 1);
        if (dir != NULL) {
            memcpy(dir, path, n);
            dir[n] = '\0';
        }
    }
    if (dir == NULL)
        return;
    fd = open(dir, O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (fd >= 0) {
        (void)fsync(fd);
        close(fd);
    }
    free(dir);
}

int fxd_atomic_commit(fxd_atomic_file *af)
{
    FILE *fp;
    int e;

    if (af == NULL || af->fp == NULL)
        return FXD_E_ARG;
    fp = af->fp;
    if (af->tmp_path == NULL) {   /* stdout: flush only; a device: flush and close */
        int bad = fflush(fp) != 0 || ferror(fp);
        e = errno;
        if (fp != stdout && fclose(fp) != 0 && !bad) {
            bad = 1;
            e = errno;
        }
        atomic_release(af);
        errno = e;
        return bad ? FXD_E_IO : FXD_OK;
    }

    if (fflush(fp) != 0 || ferror(fp) || fsync(fileno(fp)) != 0)
        goto fail;
    af->fp = NULL;
    if (fclose(fp) != 0)
        goto fail;
    if (rename(af->tmp_path, af->path) != 0)
        goto fail;
    sync_parent_dir(af->path);
    atomic_release(af);
    return FXD_OK;

fail:
    e = errno;
    if (af->fp != NULL)
        fclose(af->fp);
    unlink(af->tmp_path);
    atomic_release(af);
    errno = e;
    return FXD_E_IO;
}

void fxd_atomic_abort(fxd_atomic_file *af)
{
    int e = errno;
    if (af == NULL)
        return;
    if (af->tmp_path != NULL) {
        if (af->fp != NULL)
            fclose(af->fp);
        unlink(af->tmp_path);
    } else if (af->fp == stdout) {
        (void)fflush(af->fp);   /* stdout stays open */
    } else if (af->fp != NULL) {
        fclose(af->fp);         /* a device written directly */
    }
    atomic_release(af);
    errno = e;
}

int fxd_file_write_atomic(const char *path, const void *data, size_t len)
{
    fxd_atomic_file af;
    int rc;

    if (path == NULL || (data == NULL && len != 0))
        return FXD_E_ARG;
    rc = fxd_atomic_open(&af, path);
    if (rc != FXD_OK)
        return rc;
    if (len != 0 && fwrite(data, 1, len, af.fp) != len) {
        fxd_atomic_abort(&af);
        return FXD_E_IO;
    }
    return fxd_atomic_commit(&af);
}
