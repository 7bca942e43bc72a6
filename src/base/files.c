/* files.c — whole-file reads and relative paths for the input files
 * (files.h). */
#include "flexpm/files.h"

#include <errno.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <fcntl.h>
#include <unistd.h>

int fpm_file_open_read(const char *path, FILE **f)
{
  *f = NULL;
  int fd = open(path, O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) return errno;
  struct stat sb;
  int e = fstat(fd, &sb) != 0 ? errno
    : S_ISDIR(sb.st_mode)     ? EISDIR
    : !S_ISREG(sb.st_mode)    ? FPM_ENOTREG
                              : 0;
  if (!e && fcntl(fd, F_SETFL, fcntl(fd, F_GETFL) & ~O_NONBLOCK) != 0) e = errno;
  if (!e && !(*f = fdopen(fd, "rb"))) e = errno;
  if (e) close(fd);
  return e;
}

int fpm_file_check_regular(const char *path)
{
  struct stat sb;
  if (stat(path, &sb) != 0) return errno == ENOENT || errno == ENOTDIR ? 0 : errno;
  return S_ISREG(sb.st_mode) ? 0 : S_ISDIR(sb.st_mode) ? EISDIR : FPM_ENOTREG;
}

const char *fpm_file_strerror(int e)
{
  return e == FPM_ENOTREG ? "not a regular file (a FIFO, socket or device)" : strerror(e);
}

int fpm_file_read(const char *path, char **text, size_t *len, fpm_file_id *id)
{
  return fpm_file_read_max(path, (size_t)FPM_MAX_FILE_BYTES, text, len, id);
}

int fpm_file_read_max(const char *path, size_t max, char **text, size_t *len, fpm_file_id *id)
{
  FILE *f;
  char *buf = NULL, *t;
  size_t n = 0, cap = 0, got;
  struct stat sb;
  int e = fpm_file_open_read(path, &f);
  *text = NULL;
  if (e) return e;
  if (id) {
    id->known = fstat(fileno(f), &sb) == 0;
    id->dev = id->known ? sb.st_dev : 0;
    id->ino = id->known ? sb.st_ino : 0;
  }
  do {
    if (n + 4097 > cap) {
      cap = cap ? 2 * cap : 8192;
      if (!(t = realloc(buf, cap))) {
        e = ENOMEM;
        break;
      }
      buf = t;
    }
    got = fread(buf + n, 1, 4096, f);
    n += got;
    if (n > max)
      e = EFBIG;
    else if (got < 4096 && ferror(f))
      e = errno ? errno : EIO;
  } while (!e && got == 4096);
  fclose(f);
  if (e) {
    free(buf);
    return e;
  }
  buf[n] = '\0';
  *text = buf;
  *len = n;
  return 0;
}

char *fpm_path_dir(const char *path)
{
  const char *slash = strrchr(path, '/');
  size_t n = slash ? (size_t)(slash - path) + 1 : 0;
  char *d = malloc(n + 1);
  if (!d) return NULL;
  memcpy(d, path, n);
  d[n] = '\0';
  return d;
}

char *fpm_path_join(const char *dir, const char *name)
{
  size_t nd = name[0] == '/' ? 0 : strlen(dir), nn = strlen(name);
  char *p = malloc(nd + nn + 1);
  if (!p) return NULL;
  memcpy(p, dir, nd);
  memcpy(p + nd, name, nn + 1);
  return p;
}

char *fpm_path_printf(const char *fmt, ...)
{
  va_list ap, aq;
  va_start(ap, fmt);
  va_copy(aq, ap);
  int n = vsnprintf(NULL, 0, fmt, ap);
  va_end(ap);
  char *p = n >= 0 ? malloc((size_t)n + 1) : NULL;
  if (p) vsnprintf(p, (size_t)n + 1, fmt, aq);
  va_end(aq);
  return p;
}
