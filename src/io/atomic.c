/* atomic.c — result files that appear whole or not at all (results.h),
 * and the output directory: mkdir -p with its limits checked first.
 *
 * Opening a result file makes a temporary file beside its target
 * (TARGET.tmp.XXXXXX, mode 0644), and the caller's stream writes into it
 * through a 64 kB buffer; the first failing write(2) is kept with its errno,
 * so that a full disk or a file-size limit surfaces as itself (ENOSPC,
 * EFBIG, EDQUOT) and not as stdio's bare error flag.  (The bytes used to
 * go to memory first and to the disk at the commit; on this machine, a
 * virtual one, touching fresh memory costs some 9 us a page, and the 1 MB
 * buffer of a trajectory was 1.5 ms of a 30 ms `flexpm simulate`.)  The
 * commit, for a group of files,
 *   1. flushes, fsyncs and closes each temporary file;
 *   2. with SIGINT and SIGTERM held back, moves every existing target
 *      aside (TARGET.old.XXXXXX), renames every temporary into place, and
 *      removes the old files; if any step fails, the new files are removed
 *      and the old ones put back, so the group ends wholly old or wholly
 *      new.
 * An abort removes the temporary file; the target is never touched until
 * the commit.  Temporaries being written are listed in a small table that a
 * signal handler can empty (fpm_atomic_unlink_pending): the one piece of
 * process-wide state here, because a handler has nowhere else to look.
 * A run killed outright (SIGKILL, power loss) can leave *.tmp.* and
 * *.old.* files; the next run's claim of the directory removes them
 * (fpm_results_claim, claim.c). */
#define _GNU_SOURCE /* fopencookie, mkostemp, sync_file_range */
#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <signal.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "flexpm/files.h"
#include "flexpm/results.h"

struct fpm_atomic_file {
  FILE *fp;  /* the caller's stream, onto fd */
  int fd;    /* the temporary file, or -1 */
  int error; /* errno of the first failed write, or 0 */
  char *path;
  char *buf;  /* the stream's buffer (glibc ignores a size without one) */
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

/* PATH.SUFFIX.XXXXXX made (empty, close-on-exec: no program this process
 * may exec should hold it) with mkostemp, its name in *out; for a target
 * name too long for that (NAME_MAX), DIR/FPM_ATOMIC_LONG.SUFFIX.XXXXXX. */
static int make_unique(const char *path, const char *suffix, char **out, int *fd)
{
  const char *slash = strrchr(path, '/'), *base = slash ? slash + 1 : path;
  if (strlen(base) + 12 <= NAME_MAX)
    *out = fpm_path_printf("%s.%s.XXXXXX", path, suffix);
  else
    *out = fpm_path_printf("%.*s%s.%s.XXXXXX", (int)(base - path), path, FPM_ATOMIC_LONG, suffix);
  if (!*out) return ENOMEM;
  *fd = mkostemp(*out, O_CLOEXEC);
  if (*fd >= 0) return 0;
  int e = errno;
  free(*out);
  *out = NULL;
  return e;
}

static void atomic_release(fpm_atomic_file *af)
{
  if (af->fp) {
    if (!af->error) af->error = ECANCELED; /* abandoned: its buffer is not written */
    fclose(af->fp);
  }
  free(af->buf);
  if (af->fd >= 0) close(af->fd);
  if (af->tmp) {
    live_drop(af->tmp);
    unlink(af->tmp); /* a no-op once renamed into place */
  }
  free(af->path);
  free(af->tmp);
  free(af->old);
  free(af);
}

/* The stream's write: all of it to the temporary file, or 0 (an error,
 * for stdio) with the errno kept; after a failure, or once the file is
 * abandoned (error set), nothing more is written. */
static ssize_t file_write(void *cookie, const char *b, size_t n)
{
  fpm_atomic_file *af = cookie;
  for (size_t done = 0; done < n;) {
    if (af->error) return 0;
    ssize_t w = write(af->fd, b + done, n - done);
    if (w < 0 && errno != EINTR)
      af->error = errno;
    else if (w > 0)
      done += (size_t)w;
  }
  return (ssize_t)n;
}

#define FPM_ATOMIC_BUFFER 65536

static FILE *file_stream(fpm_atomic_file *af)
{
  static const cookie_io_functions_t io = {.write = file_write};
  FILE *f = fopencookie(af, "w", io);
  if (f && (af->buf = malloc(FPM_ATOMIC_BUFFER))) setvbuf(f, af->buf, _IOFBF, FPM_ATOMIC_BUFFER);
  return f;
}

/* The temporary file beside af->path, and the stream onto it; 0 or an
 * errno. */
static int open_temporary(fpm_atomic_file *af)
{
  struct stat sb;
  if (stat(af->path, &sb) == 0 && S_ISDIR(sb.st_mode)) return EISDIR;
  int e = make_unique(af->path, "tmp", &af->tmp, &af->fd);
  if (e) return e;
  live_add(af->tmp);
  /* mkostemp creates the file 0600; results are meant to be shared. */
  if (fchmod(af->fd, 0644) != 0) return errno;
  return (af->fp = file_stream(af)) ? 0 : ENOMEM;
}

fpm_status fpm_atomic_open(const char *path, fpm_atomic_file **out, FILE **fp, fpm_error *err)
{
  *out = NULL;
  *fp = NULL;
  fpm_atomic_file *af = calloc(1, sizeof *af);
  if (!af) return fpm_error_set(err, FPM_ERR_NOMEM, -1, 0, "out of memory");
  af->fd = -1;
  int e = (af->path = strdup(path)) ? open_temporary(af) : ENOMEM;
  if (e) {
    atomic_release(af);
    return e == ENOMEM
      ? fpm_error_set(err, FPM_ERR_NOMEM, -1, 0, "out of memory")
      : fpm_error_set(err, FPM_ERR_IO, -1, 0, "cannot write '%s': %s", path, strerror(e));
  }
  *out = af;
  *fp = af->fp;
  return FPM_OK;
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

/* Ask the kernel to start writing what the stream holds so far, without
 * waiting for it: the fsync of the commit then waits for less. */
static void start_writeback(fpm_atomic_file *af)
{
  if (fflush(af->fp) != 0) return; /* the error is kept, and the commit reports it */
#ifdef SYNC_FILE_RANGE_WRITE
  sync_file_range(af->fd, 0, 0, SYNC_FILE_RANGE_WRITE);
#endif
}

/* Step 1: the temporary file flushed, synced and closed; returns 0 or the
 * errno of the first failure. */
static int finish_temporary(fpm_atomic_file *af)
{
  int flushed = fclose(af->fp) == 0;
  af->fp = NULL;
  int e = af->error ? af->error : flushed ? 0 : EIO;
  if (!e && fsync(af->fd) != 0) e = errno;
  if (close(af->fd) != 0 && !e) e = errno;
  af->fd = -1;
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

fpm_status fpm_atomic_commit_all(fpm_atomic_file **af, int n, fpm_error *err)
{
  int e = 0, bad = 0;
  for (int k = 0; k < n; k++) /* every file's writing under way before the first fsync */
    start_writeback(af[k]);
  for (int k = 0; k < n && !e; k++)
    if ((e = finish_temporary(af[k]))) bad = k;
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
