/* atomic.c — result files that appear whole or not at all (results.h),
 * and the output directory: mkdir -p with its limits checked first.
 *
 * The caller writes into memory (a stream on a buffer grown with realloc,
 * which moves a large block by remapping its pages: open_memstream copies
 * and clears its buffer at every doubling, and for the 700 kB of a
 * trajectory that was a tenth of a whole `flexpm simulate`); nothing touches the
 * disk until the commit, which for a group of files
 *   1. writes each file's bytes to a temporary file beside its target
 *      (TARGET.tmp.XXXXXX) with write(2), fsyncs and closes it — a full
 *      disk or a file-size limit then surfaces with its own errno (ENOSPC,
 *      EFBIG, EDQUOT), which stdio's error flag would have turned into a
 *      bare "I/O error";
 *   2. with SIGINT and SIGTERM held back, moves every existing target
 *      aside (TARGET.old.XXXXXX), renames every temporary into place, and
 *      removes the old files; if any step fails, the new files are removed
 *      and the old ones put back, so the group ends wholly old or wholly
 *      new.
 * Temporaries being written are listed in a small table that a signal
 * handler can empty (fpm_atomic_unlink_pending): the one piece of
 * process-wide state here, because a handler has nowhere else to look.
 * A run killed outright (SIGKILL, power loss) can leave *.tmp.* and
 * *.old.* files; fpm_results_clean_stale (claim.c) removes them when the
 * next run claims the directory. */
#define _GNU_SOURCE /* fopencookie */
#include <errno.h>
#include <limits.h>
#include <signal.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "flexpm/files.h"
#include "flexpm/results.h"

struct fpm_atomic_file {
  FILE *fp;  /* memory stream the caller writes */
  char *buf; /* its buffer */
  size_t len, cap;
  char *path;
  char *tmp;  /* the temporary file, once made */
  char *old;  /* where the previous target went, while it is aside */
  int placed; /* the new file is at path */
};

/* ---- temporaries a signal handler removes ---------------------------------- */

#define FPM_ATOMIC_LIVE 64
static char *volatile live[FPM_ATOMIC_LIVE];

static void live_add(char *tmp)
{
  for (int k = 0; k < FPM_ATOMIC_LIVE; k++)
    if (!live[k]) {
      live[k] = tmp;
      return;
    }
}

static void live_drop(const char *tmp)
{
  for (int k = 0; k < FPM_ATOMIC_LIVE; k++)
    if (live[k] == tmp) live[k] = NULL;
}

void fpm_atomic_unlink_pending(void)
{
  for (int k = 0; k < FPM_ATOMIC_LIVE; k++) {
    char *t = live[k];
    if (t) unlink(t);
  }
}

/* ---- one file, one group ------------------------------------------------------- */

/* The memory stream's write: append, doubling the buffer as it fills; 0
 * (an error, for stdio) when memory runs out. */
static ssize_t memory_write(void *cookie, const char *b, size_t n)
{
  fpm_atomic_file *af = cookie;
  if (n > af->cap - af->len) {
    size_t cap = af->cap ? af->cap : 65536;
    while (cap - af->len < n)
      cap *= 2;
    char *p = realloc(af->buf, cap);
    if (!p) return 0;
    af->buf = p;
    af->cap = cap;
  }
  memcpy(af->buf + af->len, b, n);
  af->len += n;
  return (ssize_t)n;
}

static FILE *memory_stream(fpm_atomic_file *af)
{
  static const cookie_io_functions_t io = {.write = memory_write};
  return fopencookie(af, "w", io);
}

fpm_status fpm_atomic_open(const char *path, fpm_atomic_file **out, FILE **fp, fpm_error *err)
{
  *out = NULL;
  *fp = NULL;
  fpm_atomic_file *af = calloc(1, sizeof *af);
  if (af && (af->path = strdup(path)) && (af->fp = memory_stream(af))) {
    *out = af;
    *fp = af->fp;
    return FPM_OK;
  }
  if (af) free(af->path);
  free(af);
  return fpm_error_set(err, FPM_ERR_NOMEM, -1, 0, "out of memory");
}

fpm_status fpm_atomic_open_in(const char *dir, const char *name, fpm_atomic_file **out, FILE **fp,
                              fpm_error *err)
{
  char *path = fpm_path_printf("%s/%s", dir, name);
  fpm_status st = path ? fpm_atomic_open(path, out, fp, err)
                       : fpm_error_set(err, FPM_ERR_NOMEM, -1, 0, "out of memory");
  free(path);
  return st;
}

static void atomic_release(fpm_atomic_file *af)
{
  if (af->fp) fclose(af->fp);
  if (af->tmp) {
    live_drop(af->tmp);
    unlink(af->tmp); /* a no-op once renamed into place */
  }
  free(af->buf);
  free(af->path);
  free(af->tmp);
  free(af->old);
  free(af);
}

/* PATH.SUFFIX.XXXXXX made (empty) with mkstemp, its name in *out; for a
 * target name too long for that (NAME_MAX), DIR/FPM_ATOMIC_LONG.SUFFIX.XXXXXX. */
static int make_unique(const char *path, const char *suffix, char **out, int *fd)
{
  const char *slash = strrchr(path, '/'), *base = slash ? slash + 1 : path;
  if (strlen(base) + 12 <= NAME_MAX)
    *out = fpm_path_printf("%s.%s.XXXXXX", path, suffix);
  else
    *out = fpm_path_printf("%.*s%s.%s.XXXXXX", (int)(base - path), path, FPM_ATOMIC_LONG, suffix);
  if (!*out) return ENOMEM;
  *fd = mkstemp(*out);
  if (*fd >= 0) return 0;
  int e = errno;
  free(*out);
  *out = NULL;
  return e;
}

/* Step 1: the bytes of the memory stream in a temporary file beside the
 * target, synced and closed; returns 0 or the errno of the failure. */
static int write_temporary(fpm_atomic_file *af)
{
  int e = fclose(af->fp) != 0 ? ENOMEM : 0; /* a memory stream fails only so */
  af->fp = NULL;
  struct stat sb;
  if (!e && stat(af->path, &sb) == 0 && S_ISDIR(sb.st_mode)) e = EISDIR;
  int fd = -1;
  if (!e) e = make_unique(af->path, "tmp", &af->tmp, &fd);
  if (!e) live_add(af->tmp);
  /* mkstemp creates the file 0600; results are meant to be shared. */
  if (!e && fchmod(fd, 0644) != 0) e = errno;
  for (size_t done = 0; !e && done < af->len;) {
    ssize_t w = write(fd, af->buf + done, af->len - done);
    if (w < 0 && errno != EINTR)
      e = errno;
    else if (w > 0)
      done += (size_t)w;
  }
  if (!e && fsync(fd) != 0) e = errno;
  if (fd >= 0 && close(fd) != 0 && !e) e = errno;
  return e;
}

/* Step 2 for one file: the old target aside, the new one in place. */
static int place(fpm_atomic_file *af)
{
  struct stat sb;
  if (lstat(af->path, &sb) == 0) {
    int fd, e = make_unique(af->path, "old", &af->old, &fd);
    if (e) return e;
    close(fd);
    if (rename(af->path, af->old) != 0) {
      e = errno;
      unlink(af->old);
      free(af->old);
      af->old = NULL;
      return e;
    }
  }
  if (rename(af->tmp, af->path) != 0) return errno;
  af->placed = 1;
  return 0;
}

/* Undo place(): the new file out, the old one back. */
static void unplace(fpm_atomic_file *af)
{
  if (af->placed) unlink(af->path);
  if (af->old && rename(af->old, af->path) == 0) {
    free(af->old);
    af->old = NULL;
  }
  af->placed = 0;
}

fpm_status fpm_atomic_commit(fpm_atomic_file *af, fpm_error *err)
{
  return fpm_atomic_commit_all(&af, 1, err);
}

fpm_status fpm_atomic_commit_all(fpm_atomic_file **af, int n, fpm_error *err)
{
  int e = 0, bad = 0;
  for (int k = 0; k < n && !e; k++)
    if ((e = write_temporary(af[k]))) bad = k;
  if (!e) {
    sigset_t hold, was;
    sigemptyset(&hold);
    sigaddset(&hold, SIGINT);
    sigaddset(&hold, SIGTERM);
    sigprocmask(SIG_BLOCK, &hold, &was);
    for (int k = 0; k < n && !e; k++)
      if ((e = place(af[k]))) bad = k;
    for (int k = 0; k < n; k++) {
      if (e)
        unplace(af[k]);
      else if (af[k]->old && unlink(af[k]->old) == 0) {
        free(af[k]->old);
        af[k]->old = NULL;
      }
    }
    sigprocmask(SIG_SETMASK, &was, NULL);
  }
  if (e)
    fpm_error_set(err, FPM_ERR_IO, -1, 0, "cannot write '%s': %s%s", af[bad]->path, strerror(e),
                  n > 1 ? " (the files of the set are left as they were)" : "");
  for (int k = 0; k < n; k++)
    atomic_release(af[k]);
  return e ? FPM_ERR_IO : FPM_OK;
}

void fpm_atomic_abort(fpm_atomic_file *af)
{
  if (af) atomic_release(af);
}
