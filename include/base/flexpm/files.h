/* files.h — reading config, study and problem files, and the paths between
 * them (a base or problem named relative to the file that names it).
 * Shared by config.c and study.c. */
#ifndef FPM_STUDY_FILES_H
#define FPM_STUDY_FILES_H

#include <stddef.h>
#include <sys/types.h>

/* Larger input files are refused (EFBIG): a config is a few kB. */
#define FPM_MAX_FILE_BYTES (4L << 20)

/* A file's identity: two names of one file (a/../b.yaml, links) are the
 * same file, so cycles of bases are found by device and inode, not name. */
typedef struct {
  int known; /* 0 for a config given as a string */
  dev_t dev;
  ino_t ino;
} fpm_file_id;

/* Read the whole of PATH into a NUL-terminated *TEXT (caller frees) of
 * *LEN bytes, and its identity into *ID unless ID is NULL.  Returns 0 or an
 * errno value (EFBIG beyond FPM_MAX_FILE_BYTES, ENOMEM). */
int fpm_file_read(const char *path, char **text, size_t *len, fpm_file_id *id);

/* PATH's directory with a trailing '/', or "" (the current directory);
 * NULL when out of memory.  Caller frees. */
char *fpm_path_dir(const char *path);

/* NAME relative to DIR (from fpm_path_dir); an absolute NAME is kept.
 * NULL when out of memory.  Caller frees. */
char *fpm_path_join(const char *dir, const char *name);

#endif
