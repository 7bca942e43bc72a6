/* atomic.c — temporary-file-and-rename writes and mkdir -p (results.h).
 *
 * The caller writes into memory (open_memstream); the bytes go to the
 * temporary file with write(2) at commit.  A full disk or a file-size limit
 * then surfaces with its own errno (ENOSPC, EFBIG, EDQUOT), which stdio's
 * error flag would have turned into a bare "I/O error". */
#include <errno.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "flexpm/results.h"

struct fpm_atomic_file {
  FILE *fp;    /* memory stream the caller writes */
  char *buf;   /* its buffer */
  size_t len;
  int fd;      /* the temporary file, −1 once closed */
  char *path;
  char *tmp;
};

fpm_status fpm_results_mkdir(const char *dir, fpm_error *err)
{
  char buf[4096];
  size_t len = strlen(dir);
  if (len == 0 || len >= sizeof buf)
    return fpm_error_set(err, FPM_ERR_IO, -1, 0, "output directory name '%s' is invalid", dir);
  memcpy(buf, dir, len + 1);
  for (size_t k = 1; k <= len; k++) {
    if (buf[k] != '/' && buf[k] != '\0')
      continue;
    char c = buf[k];
    buf[k] = '\0';
    if (mkdir(buf, 0777) != 0 && errno != EEXIST)
      return fpm_error_set(err, FPM_ERR_IO, -1, 0, "cannot create directory '%s': %s", buf,
                           strerror(errno));
    buf[k] = c;
  }
  struct stat sb;
  if (stat(dir, &sb) != 0 || !S_ISDIR(sb.st_mode))
    return fpm_error_set(err, FPM_ERR_IO, -1, 0, "'%s' is not a directory", dir);
  return FPM_OK;
}

fpm_status fpm_atomic_open(const char *path, fpm_atomic_file **out, FILE **fp,
                           fpm_error *err)
{
  *out = NULL;
  *fp = NULL;
  fpm_atomic_file *af = calloc(1, sizeof *af);
  size_t len = strlen(path);
  if (af) {
    af->path = strdup(path);
    af->tmp = malloc(len + 16);
  }
  if (!af || !af->path || !af->tmp) {
    if (af) {
      free(af->path);
      free(af->tmp);
    }
    free(af);
    return fpm_error_set(err, FPM_ERR_NOMEM, -1, 0, "out of memory");
  }
  snprintf(af->tmp, len + 16, "%s.tmp.XXXXXX", path);
  int fd = mkstemp(af->tmp);
  /* mkstemp creates the file 0600; results are meant to be shared. */
  af->fd = fd;
  if (fd < 0 || fchmod(fd, 0644) != 0 || !(af->fp = open_memstream(&af->buf, &af->len))) {
    int e = errno;
    if (fd >= 0) {
      close(fd);
      unlink(af->tmp);
    }
    fpm_error_set(err, FPM_ERR_IO, -1, 0, "cannot write '%s': %s", path, strerror(e));
    free(af->path);
    free(af->tmp);
    free(af);
    return FPM_ERR_IO;
  }
  *out = af;
  *fp = af->fp;
  return FPM_OK;
}

static void atomic_release(fpm_atomic_file *af)
{
  free(af->buf);
  free(af->path);
  free(af->tmp);
  free(af);
}

/* Every byte of the memory stream into the temporary file, synced and
 * closed; returns 0 or the errno of the first failure. */
static int atomic_finish(fpm_atomic_file *af)
{
  int e = fclose(af->fp) != 0 ? ENOMEM : 0; /* a memory stream fails only so */
  af->fp = NULL;
  for (size_t done = 0; !e && done < af->len;) {
    ssize_t w = write(af->fd, af->buf + done, af->len - done);
    if (w < 0 && errno != EINTR)
      e = errno;
    else if (w > 0)
      done += (size_t)w;
  }
  if (!e && fsync(af->fd) != 0)
    e = errno;
  if (close(af->fd) != 0 && !e)
    e = errno;
  af->fd = -1;
  return e;
}

fpm_status fpm_atomic_commit(fpm_atomic_file *af, fpm_error *err)
{
  return fpm_atomic_commit_all(&af, 1, err);
}

fpm_status fpm_atomic_commit_all(fpm_atomic_file **af, int n, fpm_error *err)
{
  /* Phase 1: every file complete on disk, and no target in the way. */
  int e = 0, bad = -1;
  for (int k = 0; k < n; k++) {
    int ek = atomic_finish(af[k]);
    struct stat sb;
    if (!ek && stat(af[k]->path, &sb) == 0 && S_ISDIR(sb.st_mode))
      ek = EISDIR;
    if (ek && !e) {
      e = ek;
      bad = k;
    }
  }
  /* Phase 2: rename in order; on a failure take back what was placed, so
   * that the set of files appears whole or not at all. */
  int placed = 0;
  for (; !e && placed < n; placed++)
    if (rename(af[placed]->tmp, af[placed]->path) != 0) {
      e = errno;
      bad = placed;
      break;
    }
  if (e) {
    fpm_error_set(err, FPM_ERR_IO, -1, 0, "cannot write '%s': %s", af[bad]->path, strerror(e));
    for (int k = 0; k < n; k++)
      unlink(k < placed ? af[k]->path : af[k]->tmp);
  }
  for (int k = 0; k < n; k++)
    atomic_release(af[k]);
  return e ? FPM_ERR_IO : FPM_OK;
}

void fpm_atomic_abort(fpm_atomic_file *af)
{
  if (!af)
    return;
  if (af->fp)
    fclose(af->fp);
  if (af->fd >= 0)
    close(af->fd);
  unlink(af->tmp);
  atomic_release(af);
}
