/* files.c — whole-file reads and relative paths for the input files
 * (files.h). */
#include "flexpm/files.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

int fpm_file_read(const char *path, char **text, size_t *len, fpm_file_id *id)
{
  FILE *f = fopen(path, "rb");
  char *buf = NULL, *t;
  size_t n = 0, cap = 0, got;
  struct stat sb;
  int e = 0;
  *text = NULL;
  if (!f) return errno;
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
    if (n > (size_t)FPM_MAX_FILE_BYTES) e = EFBIG;
    else if (got < 4096 && ferror(f)) e = errno ? errno : EIO;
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
