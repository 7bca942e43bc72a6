/* files.h — reading config, study and problem files, and the paths between
 * them (a base or problem named relative to the file that names it).
 * Shared by config.c and study.c. */
#ifndef FPM_STUDY_FILES_H
#define FPM_STUDY_FILES_H

#include <stddef.h>
#include <stdio.h>
#include <sys/types.h>

/* Larger input files are refused (EFBIG): a config is a few kB.  Result
 * files read back (summary.json, optimum.json, sweep.json of up to the
 * 100 000 points a sweep may have) may be larger. */
#define FPM_MAX_FILE_BYTES (4L << 20)
#define FPM_MAX_RESULT_BYTES (1L << 30)

/* A file's identity: two names of one file (a/../b.yaml, links) are the
 * same file, so cycles of bases are found by device and inode, not name. */
typedef struct {
  int known; /* 0 for a config given as a string */
  dev_t dev;
  ino_t ino;
} fpm_file_id;

/* What fpm_file_open_read returns for a path that is neither a regular
 * file nor a directory (EISDIR): a FIFO, socket or device.  errno values
 * are positive. */
#define FPM_ENOTREG (-1)

/* Open PATH for reading if it is a regular file, without blocking on a
 * FIFO (opened non-blocking, checked with fstat, then made blocking): 0,
 * EISDIR, FPM_ENOTREG or another errno value. */
int fpm_file_open_read(const char *path, FILE **f);

/* 0 if PATH is a regular file or does not exist, else FPM_ENOTREG (or
 * the errno of stat): for files another library opens (SQLite). */
int fpm_file_check_regular(const char *path);

/* strerror, and "not a regular file" for FPM_ENOTREG. */
const char *fpm_file_strerror(int e);

/* Read the whole of PATH into a NUL-terminated *TEXT (caller frees) of
 * *LEN bytes, and its identity into *ID unless ID is NULL.  Returns 0,
 * FPM_ENOTREG (fpm_file_open_read) or an errno value (EFBIG beyond
 * FPM_MAX_FILE_BYTES, ENOMEM). */
int fpm_file_read(const char *path, char **text, size_t *len, fpm_file_id *id);
/* The same with a limit of MAX bytes. */
int fpm_file_read_max(const char *path, size_t max, char **text, size_t *len, fpm_file_id *id);

/* PATH's directory with a trailing '/', or "" (the current directory);
 * NULL when out of memory.  Caller frees. */
char *fpm_path_dir(const char *path);

/* NAME relative to DIR (from fpm_path_dir); an absolute NAME is kept.
 * NULL when out of memory.  Caller frees. */
char *fpm_path_join(const char *dir, const char *name);

/* A path (or any text) made by printf FMT, of whatever length: no fixed
 * buffer cuts it.  NULL when out of memory.  Caller frees. */
char *fpm_path_printf(const char *fmt, ...)
#if defined(__GNUC__)
  __attribute__((format(printf, 1, 2)))
#endif
  ;

#endif
