/* lapack.h — the LAPACKE routines flexpm calls, loaded on first use.
 *
 * LAPACK is 7 of the 14 shared libraries of `flexpm` (liblapacke,
 * liblapack, libblas, libtmglib, libgfortran, libgcc_s, libquadmath), and
 * linked, their 5000 symbol bindings were 1.8 ms of every process's 4 ms
 * start (docs/performance.md), though most commands never call it: a
 * simulation, a plain sweep point.  So flexpm does not link LAPACK: the
 * first call of fpm_lapack() loads liblapacke.so.3 (dlopen) and resolves the
 * routines below, and every call goes through the table,
 *
 *     fpm_lapack()->dgesv(LAPACK_ROW_MAJOR, n, nrhs, A, lda, ipiv, B, ldb)
 *
 * with LAPACKE's own prototypes.  Where LAPACK cannot be loaded, the process
 * stops with the loader's reason and exit status 127, as the dynamic linker
 * would have stopped it at start-up; a routine that flexpm calls and the
 * library lacks stops it likewise, at the first call of fpm_lapack().
 * Thread-safe (pthread_once).
 */
#ifndef FLEXPM_LAPACK_H
#define FLEXPM_LAPACK_H

#include <lapacke.h>

typedef struct {
  __typeof__(LAPACKE_dgesv) *dgesv;
  __typeof__(LAPACKE_zgesv) *zgesv;
  __typeof__(LAPACKE_dgeev) *dgeev;
  __typeof__(LAPACKE_dgesvd) *dgesvd;
  __typeof__(LAPACKE_dsygv) *dsygv;
  __typeof__(LAPACKE_dgelsd) *dgelsd;
} fpm_lapack_api;

/* The routines, loaded at the first call. */
const fpm_lapack_api *fpm_lapack(void);

/* The file fpm_lapack() loads: liblapacke.so.3, or what the build sets
 * with -DFPM_LAPACKE_SONAME="...". */
const char *fpm_lapack_library(void);

#endif
